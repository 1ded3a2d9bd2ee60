#include "keystore.hpp"

#include <cstdlib>
#include <set>
#include <stdexcept>

#include "chassis/dds/dds.hpp"
#include "chassis/service/endpoints.hpp"

namespace chassis::launcher {

std::vector<Identity> identities(const Deployment& d) {
  std::vector<Identity> out;
  for (const auto& h : d.hosts) {
    for (const auto* s : d.services_on(h.name)) {
      if (s->name == "launcher" || s->name == "status") {
        throw std::runtime_error(s->config_line + ": service '" + s->name + "': the name is the host's " +
                                                (s->name == "launcher" ? "chassis-launch" : "chassis-status") +
                                                " identity under DDS Security; name the service otherwise");
      }
      const std::string role = endpoints::role_of(s->executable.string(), s->command);
      if (role.empty()) {
        throw std::runtime_error(s->config_line + ": service '" + s->name + "' runs " + s->executable.filename().string() +
                                                ", which has no row in the endpoint table "
                                                "(libs/service/src/endpoints.cpp): DDS Security cannot say what it "
                                                "may publish and read");
      }
      out.push_back({s->name + "@" + h.name, h.name, role, s});
    }
    out.push_back({"launcher@" + h.name, h.name, "launcher", nullptr});
    out.push_back({"status@" + h.name, h.name, "status", nullptr});
  }
  return out;
}

std::filesystem::path identity_dir(const std::filesystem::path& keystore, const std::string& host,
                                   const std::string& name) {
  return keystore / host / name;
}

void check_host_share(const Deployment& d, const HostSpec& host) {
  if (!d.secured()) return;
  std::string problems;
  for (const auto& id : identities(d)) {
    if (id.host != host.name) continue;
    const auto dir = identity_dir(d.keystore, host.name, id.name);
    if (!std::filesystem::is_directory(dir)) {
      problems += "\n  " + id.name + ": no identity directory " + dir.string();
      continue;
    }
    try {
      (void)dds::check_security_files(dds::SecurityFiles::in_directory(dir.string()));
    } catch (const dds::Error& e) {
      problems += "\n  " + id.name + ": " + e.what();
    }
  }
  if (!problems.empty()) {
    throw std::runtime_error("DDS Security: host " + host.name + "'s share of the keystore " + d.keystore.string() +
                             " is not usable:" + problems +
                             "\n(provision it with chassis-security provision " + d.file.string() +
                             ", and copy the host " + (d.keystore / host.name).string() + "/)");
  }
}

std::string default_vendor() {
  const char* v = std::getenv("CHASSIS_DDS");
  return v != nullptr && *v != '\0' ? v : "cyclonedds";
}

void check_secured_vendors(const Deployment& d, const std::string& fallback) {
  if (!d.secured()) return;
  std::set<std::string> vendors;
  std::string example[2];
  auto note = [&](const std::string& vendor, const std::string& who) {
    vendors.insert(vendor);
    example[vendor == "fastdds" ? 0 : 1] = who;
  };
  for (const auto& h : d.hosts) {
    // The host's launcher and status tool run its host settings.
    note(d.dds_for_host(h.name).vendor.value_or(fallback), "launcher@" + h.name);
  }
  for (const auto& s : d.services) note(d.dds_for(s).vendor.value_or(fallback), s.name + "@" + s.host);
  if (vendors.size() > 1) {
    throw std::runtime_error(
        "deployment '" + d.name + "': DDS Security with both vendors (" + example[0] + " on Fast DDS, " + example[1] +
        " on Cyclone DDS): Debian's Fast DDS 2.9 and Cyclone DDS 0.10 cannot complete a secured handshake that the "
        "Fast DDS participant begins (Cyclone: \"Failed to convert octet sequence to ASN1 integer\"), so some of "
        "these participants would never talk. Run every process of a secured deployment on one vendor "
        "(docs/security.md, \"Fast DDS and Cyclone DDS together\")");
  }
}

}  // namespace chassis::launcher
