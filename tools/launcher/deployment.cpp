#include "deployment.hpp"

#include <arpa/inet.h>
#include <net/if.h>
#include <unistd.h>

#include <algorithm>
#include <functional>
#include <set>
#include <stdexcept>

#include "keystore.hpp"

namespace chassis::launcher {
namespace {

DdsSettings read_dds(const config::Node& n) {
  DdsSettings d;
  if (auto v = n.find<std::string>("vendor", config::one_of({"fastdds", "cyclonedds"}))) d.vendor = *v;
  if (auto v = n.find<std::uint32_t>("domain", config::in_range(0u, 232u))) d.domain = *v;
  if (auto v = n.find<std::string>("partition")) d.partition = *v;
  return d;
}

std::filesystem::path resolve_executable(const config::Node& n, const std::string& name,
                                         const std::filesystem::path& bin_dir, const std::filesystem::path& base) {
  std::filesystem::path p = name;
  if (p.is_absolute()) return p;
  if (name.find('/') != std::string::npos) return std::filesystem::weakly_canonical(base / p);
  if (std::filesystem::exists(bin_dir / p)) return bin_dir / p;
  // Fall back to PATH (an installed stack, or a tool such as cyclictest).
  if (const char* path = std::getenv("PATH")) {
    std::string_view rest = path;
    while (!rest.empty()) {
      const auto colon = rest.find(':');
      const std::filesystem::path dir(std::string(rest.substr(0, colon)));
      if (access((dir / p).c_str(), X_OK) == 0) return dir / p;
      if (colon == std::string_view::npos) break;
      rest.remove_prefix(colon + 1);
    }
  }
  n.fail("executable '" + name + "' not found in " + bin_dir.string() + " nor on PATH (build it, or give a path)");
}

bool is_loopback(const std::string& address) { return address.rfind("127.", 0) == 0; }

constexpr std::size_t kMaxHostName = 16;    // leaves room for the service name in a header.source
constexpr std::size_t kMaxSourceName = 31;  // MessageHeader.source is a string<31>

// Names end up in DDS headers, file names and systemd unit names.
void check_name(const config::Node& n, const std::string& name, const char* what, std::size_t max) {
  const bool ok = !name.empty() && name.size() <= max && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
  if (!ok) {
    n.fail(std::string(what) + " name '" + name + "': expected 1 to " + std::to_string(max) +
           " letters, digits, '-' or '_' (it becomes part of \"<service>@<host>\", at most " +
           std::to_string(kMaxSourceName) + " characters, and of file and unit names)");
  }
}

}  // namespace

DdsSettings merge(const DdsSettings& base, const DdsSettings& over) {
  DdsSettings d = base;
  if (over.vendor) d.vendor = over.vendor;
  if (over.domain) d.domain = over.domain;
  if (over.partition) d.partition = over.partition;
  return d;
}

std::string to_string(Restart r) {
  switch (r) {
    case Restart::Never: return "never";
    case Restart::OnFailure: return "on-failure";
    case Restart::Always: return "always";
  }
  return "?";
}

Deployment load_deployment(const std::filesystem::path& file, const std::filesystem::path& bin_dir,
                           const Overrides& overrides) {
  const auto root = config::Node::load_file(file);
  const auto base = std::filesystem::absolute(file).parent_path();
  Deployment d;
  d.file = std::filesystem::absolute(file);
  d.name = root.get<std::string>("name");
  check_name(root.at("name"), d.name, "deployment", 63);
  if (auto n = root.child("dds")) d.dds = read_dds(*n);

  if (auto sec = root.child("security")) {
    const auto k = std::filesystem::path(sec->get<std::string>("keystore"));
    d.keystore = k.is_absolute() ? k : base / k;
  }
  if (!overrides.keystore.empty()) d.keystore = std::filesystem::absolute(overrides.keystore);

  if (auto c = root.child("clock")) {
    d.max_clock_offset_ms = c->get_or<double>("max_offset_ms", d.max_clock_offset_ms, config::in_range(0.01, 10000.0));
  }
  if (auto sd = root.child("shutdown")) {
    d.shutdown.estop = sd->get_or<bool>("estop", d.shutdown.estop);
    d.shutdown.rest_timeout_ms = sd->get_or<int>("rest_timeout_ms", d.shutdown.rest_timeout_ms, config::in_range(0, 60000));
    d.shutdown.rest_speed_radps =
        sd->get_or<double>("rest_speed_radps", d.shutdown.rest_speed_radps, config::in_range(0.001, 10.0));
  }

  const auto hosts = root.at("hosts");
  const auto host_entries = hosts.entries();
  for (const auto& [name, h] : host_entries) {
    check_name(h, name, "host", kMaxHostName);
    HostSpec host;
    host.name = name;
    // One computer may leave its address out; several must each name theirs.
    host.address = host_entries.size() == 1 ? h.get_or<std::string>("address", host.address)
                                            : h.get<std::string>("address");
    in_addr parsed{};
    if (inet_pton(AF_INET, host.address.c_str(), &parsed) != 1) {
      h.at("address").fail("expected an IPv4 address such as 192.168.10.2, got '" + host.address + "'");
    }
    host.interface = h.get_or<std::string>("interface", "");
    if (h.has("interface") && (host.interface.empty() || host.interface.size() >= IFNAMSIZ)) {
      h.at("interface").fail("expected a network interface name of 1 to " + std::to_string(IFNAMSIZ - 1) +
                             " characters, got '" + host.interface + "'");
    }
    if (auto n = h.child("dds")) host.dds = read_dds(*n);
    d.hosts.push_back(host);
  }
  if (d.hosts.empty()) hosts.fail("expected at least one host");
  if (d.multi_host()) {
    // Every host must reach every other: loopback cannot, and two hosts on
    // one address would be one participant range fighting over its ports.
    for (const auto& [name, h] : host_entries) {
      const auto& address = d.host(name)->address;
      if (is_loopback(address)) {
        h.at("address").fail("loopback address " + address +
                             " in a deployment over several computers; give the address the other hosts reach it at");
      }
      for (const auto& other : d.hosts) {
        if (other.name == name) break;  // the later of two is the one named
        if (other.address == address) h.at("address").fail("address " + address + " is also host '" + other.name + "'s");
      }
    }
  }

  const auto defaults = root.child("defaults");
  // Plausible ranges, argued in docs/deployment.md; a service's own keys take the same.
  const auto stop_range = config::in_range(1, 600'000);
  const auto ready_range = config::in_range(1, 3'600'000);
  const auto restarts_range = config::in_range(0, 1000);
  const auto delay_range = config::in_range(0, 3'600'000);
  auto def_int = [&](const char* key, int fallback, config::InRange<int> range) {
    return defaults ? defaults->get_or<int>(key, fallback, range) : fallback;
  };
  const int default_stop = def_int("stop_timeout_ms", 3000, stop_range);
  const int default_ready = def_int("ready_timeout_ms", 15000, ready_range);
  const int default_restarts = def_int("max_restarts", 3, restarts_range);
  const int default_delay = def_int("restart_delay_ms", 500, delay_range);

  std::vector<ServiceSpec> specs;
  std::map<std::string, config::Node> nodes;
  const auto services = root.at("services");
  for (const auto& [name, s] : services.entries()) {
    if (!s.get_or<bool>("enabled", true)) {
      s.mark_used();
      continue;
    }
    ServiceSpec spec;
    spec.name = name;
    spec.config_line = s.where();
    spec.host = s.get<std::string>("host");
    if (d.host(spec.host) == nullptr) {
      s.fail("host '" + spec.host + "' is not among the deployment's hosts");
    }
    // "<service>@<host>" is every sample's header.source, a string<31>.
    check_name(s, name, "service", kMaxSourceName - 1 - spec.host.size());
    spec.executable = resolve_executable(s, s.get_or<std::string>("executable", name), bin_dir, base);
    if (auto c = s.find<std::string>("config")) {
      spec.config = std::filesystem::path(*c).is_absolute() ? std::filesystem::path(*c) : base / *c;
      if (!std::filesystem::exists(*spec.config)) {
        s.fail("config file '" + spec.config->string() + "' does not exist");
      }
    }
    spec.command = s.get_or<std::vector<std::string>>("command", {});
    spec.args = s.get_or<std::vector<std::string>>("args", {});
    if (auto n = s.child("dds")) spec.dds = read_dds(*n);
    spec.priority = s.get_or<int>("priority", 0, config::in_range(0, 99));
    if (spec.priority > 0) {
      spec.process_priority = s.get_or<int>("process_priority", 1, config::in_range(1, 98));
      if (spec.process_priority >= spec.priority) {
        s.at("process_priority").fail("must be below the loop's priority " + std::to_string(spec.priority) +
                                      ", or the DDS threads would preempt the control loop");
      }
    } else {
      spec.process_priority = s.get_or<int>("process_priority", 0, config::in_range(0, 98));
    }
    spec.cpus = s.get_or<std::vector<int>>("cpus", {}, config::in_range(0, 1023));
    spec.restart = s.get_enum_or<Restart>("restart", Restart::OnFailure,
                                          {{"never", Restart::Never},
                                           {"on-failure", Restart::OnFailure},
                                           {"always", Restart::Always}});
    spec.max_restarts = s.get_or<int>("max_restarts", default_restarts, restarts_range);
    spec.restart_delay_ms = s.get_or<int>("restart_delay_ms", default_delay, delay_range);
    spec.ready_line = s.get_or<std::string>("ready", name + " ready");
    if (spec.ready_line == "none") spec.ready_line.clear();
    spec.ready_timeout_ms = s.get_or<int>("ready_timeout_ms", default_ready, ready_range);
    spec.stop_timeout_ms = s.get_or<int>("stop_timeout_ms", default_stop, stop_range);
    spec.required = s.get_or<bool>("required", true);
    const auto stem = spec.executable.stem().string();
    spec.vehicle_interface = s.get_or<bool>("vehicle_interface", stem == "sim" || stem == "can_gateway");
    spec.depends_on = s.get_or<std::vector<std::string>>("depends_on", {});
    if (auto e = s.child("env")) {
      for (const auto& [k, v] : e->entries()) spec.env[k] = v.as<std::string>();
    }
    nodes.emplace(name, s);
    specs.push_back(std::move(spec));
  }
  // Who drives and may release a stop: services of this deployment by name,
  // or "<service>@<host>" for a console it does not launch.
  if (auto ops = root.child("operators")) {
    for (const auto& item : ops->items()) {
      const auto entry = item.as<std::string>();
      const auto at = entry.find('@');
      if (at != std::string::npos) {
        check_name(item, entry.substr(0, at), "operator service", kMaxSourceName);
        check_name(item, entry.substr(at + 1), "operator host", kMaxHostName);
        d.operators.push_back(entry);
        continue;
      }
      auto it = std::find_if(specs.begin(), specs.end(), [&](const ServiceSpec& x) { return x.name == entry; });
      if (it == specs.end()) {
        item.fail("operators: no service named '" + entry + "' (name one of the services, or write <service>@<host>)");
      }
      d.operators.push_back(it->name + "@" + it->host);
    }
    if (d.operators.empty()) ops->fail("operators: name at least one operator console (by default every teleop)");
  } else {
    for (const auto& spec : specs) {
      if (spec.executable.stem() == "teleop") d.operators.push_back(spec.name + "@" + spec.host);
    }
  }
  root.check_all_used();

  for (const auto& name : overrides.skip) {
    auto it = std::find_if(specs.begin(), specs.end(), [&](const ServiceSpec& x) { return x.name == name; });
    if (it == specs.end()) throw std::runtime_error("--skip " + name + ": no enabled service of that name");
    for (const auto& other : specs) {
      if (std::find(other.depends_on.begin(), other.depends_on.end(), name) != other.depends_on.end() &&
          std::find(overrides.skip.begin(), overrides.skip.end(), other.name) == overrides.skip.end()) {
        throw std::runtime_error("--skip " + name + ": service '" + other.name + "' depends on it (skip that too)");
      }
    }
    specs.erase(it);
  }

  // Named copies rather than structured bindings: clang before 16 (the fuzz build) refuses a lambda
  // that captures a binding.
  for (const auto& entry : overrides.config) {
    const auto& name = entry.first;
    const auto& path = entry.second;
    auto it = std::find_if(specs.begin(), specs.end(), [&](const ServiceSpec& x) { return x.name == name; });
    if (it == specs.end()) throw std::runtime_error("--config-for " + name + ": no enabled service of that name");
    if (!std::filesystem::exists(path)) throw std::runtime_error("--config-for " + name + ": no file " + path.string());
    it->config = std::filesystem::absolute(path);
  }
  for (const auto& entry : overrides.args) {
    const auto& name = entry.first;
    const auto& extra = entry.second;
    auto it = std::find_if(specs.begin(), specs.end(), [&](const ServiceSpec& x) { return x.name == name; });
    if (it == specs.end()) throw std::runtime_error("--arg-for " + name + ": no enabled service of that name");
    it->args.insert(it->args.end(), extra.begin(), extra.end());
  }

  // Start order: dependencies first, otherwise file order; cycles and
  // unknown names are errors at the service that names them.
  std::map<std::string, const ServiceSpec*> by_name;
  for (const auto& s : specs) by_name[s.name] = &s;
  std::set<std::string> done, visiting;
  std::function<void(const ServiceSpec&)> visit = [&](const ServiceSpec& s) {
    if (done.contains(s.name)) return;
    if (visiting.contains(s.name)) nodes.at(s.name).fail("dependency cycle through '" + s.name + "'");
    visiting.insert(s.name);
    for (const auto& dep : s.depends_on) {
      auto it = by_name.find(dep);
      if (it == by_name.end()) nodes.at(s.name).fail("depends_on: no enabled service named '" + dep + "'");
      if (it->second->host != s.host) {
        nodes.at(s.name).fail("depends_on: '" + dep + "' runs on host '" + it->second->host +
                              "'; dependencies are per host");
      }
      visit(*it->second);
    }
    visiting.erase(s.name);
    done.insert(s.name);
    d.services.push_back(s);
  };
  for (const auto& s : specs) visit(s);
  return d;
}

std::string Deployment::operators_env() const {
  std::string s;
  for (const auto& o : operators) s += (s.empty() ? "" : ",") + o;
  return s;
}

std::vector<std::string> command_line(const ServiceSpec& s) {
  std::vector<std::string> argv{s.executable.string()};
  argv.insert(argv.end(), s.command.begin(), s.command.end());
  if (s.config) {
    argv.push_back("--config");
    argv.push_back(s.config->string());
  }
  if (s.name != s.executable.stem().string()) {
    argv.push_back("--name");
    argv.push_back(s.name);
  }
  argv.insert(argv.end(), s.args.begin(), s.args.end());
  return argv;
}

std::map<std::string, std::string> service_environment(const Deployment& d, const HostSpec& host,
                                                       const ServiceSpec& s,
                                                       const std::filesystem::path& dds_config_dir) {
  std::map<std::string, std::string> env;
  const DdsSettings dds = d.dds_for(s);
  if (dds.vendor) env["CHASSIS_DDS"] = *dds.vendor;
  if (dds.domain) env["CHASSIS_DDS_DOMAIN"] = std::to_string(*dds.domain);
  if (dds.partition) env["CHASSIS_DDS_PARTITION"] = *dds.partition;
  if (!dds_config_dir.empty()) env["CHASSIS_DDS_CONFIG_DIR"] = dds_config_dir.string();
  // DDS Security: the service's own identity (keystore.hpp).
  if (d.secured()) env["CHASSIS_DDS_SECURITY"] = identity_dir(d.keystore, host.name, s.name + "@" + host.name).string();
  env["CHASSIS_HOST"] = host.name;
  if (s.priority > 0) env["CHASSIS_RT_PRIORITY"] = std::to_string(s.priority);
  if (!d.operators.empty()) env["CHASSIS_OPERATORS"] = d.operators_env();  // who may drive and release
  for (const auto& [k, v] : s.env) env[k] = v;
  return env;
}

std::vector<const ServiceSpec*> Deployment::services_on(const std::string& h) const {
  std::vector<const ServiceSpec*> out;
  for (const auto& s : services) {
    if (s.host == h) out.push_back(&s);
  }
  return out;
}

const HostSpec* Deployment::host(const std::string& n) const {
  for (const auto& h : hosts) {
    if (h.name == n) return &h;
  }
  return nullptr;
}

const ServiceSpec* Deployment::service(const std::string& n) const {
  for (const auto& s : services) {
    if (s.name == n) return &s;
  }
  return nullptr;
}

bool Deployment::multi_host() const {
  return std::any_of(hosts.begin(), hosts.end(), [](const HostSpec& h) { return !is_loopback(h.address); });
}

DdsSettings Deployment::dds_for_host(const std::string& h) const {
  const HostSpec* spec = host(h);
  return spec != nullptr ? merge(dds, spec->dds) : dds;
}

DdsSettings Deployment::dds_for(const ServiceSpec& s) const { return merge(dds_for_host(s.host), s.dds); }

const HostSpec& select_host(const Deployment& d, const std::string& requested) {
  std::string names;
  for (const auto& h : d.hosts) names += (names.empty() ? "" : ", ") + h.name;
  if (!requested.empty()) {
    if (const auto* h = d.host(requested)) return *h;
    throw std::runtime_error(d.file.string() + ": no host '" + requested + "' (hosts: " + names + ")");
  }
  char buf[256] = {};
  gethostname(buf, sizeof buf - 1);
  if (const auto* h = d.host(buf)) return *h;
  if (d.hosts.size() == 1) return d.hosts.front();
  throw std::runtime_error(d.file.string() + ": this machine ('" + std::string(buf) +
                           "') is none of the hosts (" + names + "); choose one with --host");
}

}  // namespace chassis::launcher
