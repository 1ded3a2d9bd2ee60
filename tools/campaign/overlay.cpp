#include "overlay.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <stdexcept>

namespace chassis::campaign {
namespace fs = std::filesystem;
namespace {

// A path written in `from` (relative to it), as written in a file at `to`.
std::string repoint(const fs::path& from, const std::string& p, const fs::path& to) {
  const fs::path abs = fs::path(p).is_absolute() ? fs::path(p) : fs::weakly_canonical(from.parent_path() / p);
  return fs::relative(abs, fs::weakly_canonical(fs::absolute(to).parent_path())).string();
}

std::string relative_from(const fs::path& target, const fs::path& to) {
  return fs::relative(fs::weakly_canonical(target), fs::weakly_canonical(fs::absolute(to).parent_path())).string();
}

void repoint_key(YAML::Node node, const char* key, const fs::path& from, const fs::path& to) {
  if (node[key] && node[key].IsScalar()) node[key] = repoint(from, node[key].as<std::string>(), to);
}

void write(const YAML::Node& root, const fs::path& out, const std::string& header) {
  YAML::Emitter e;
  e.SetIndent(2);
  e << root;
  if (!e.good()) throw std::runtime_error("cannot write " + out.string() + ": " + e.GetLastError());
  fs::create_directories(fs::absolute(out).parent_path());
  std::ofstream f(out);
  std::string h = header;
  std::string commented;
  for (std::size_t start = 0; start < h.size();) {
    const auto end = h.find('\n', start);
    commented += "# " + h.substr(start, end == std::string::npos ? std::string::npos : end - start) + "\n";
    if (end == std::string::npos) break;
    start = end + 1;
  }
  f << commented << e.c_str() << "\n";
  if (!f) throw std::runtime_error("cannot write " + out.string());
}

YAML::Node load(const fs::path& p) {
  try {
    return YAML::LoadFile(p.string());
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(p.string() + ": " + e.what());
  }
}

}  // namespace

void write_channel(const fs::path& base, const fs::path& out, const ChannelValues& v, const std::string& header) {
  YAML::Node root = load(base);
  root["gains"]["kp"] = v.kp;
  root["gains"]["ki"] = v.ki;
  root["gains"]["kd"] = v.kd;
  if (root["fuzzy"]) {
    YAML::Node f = root["fuzzy"];
    repoint_key(f, "rule_base", base, out);
    YAML::Node s = f["scale"];
    if (v.ke) s["ke"] = *v.ke;
    if (v.kec) s["kec"] = *v.kec;
    if (v.kup) s["kup"] = *v.kup;
    if (v.kui) s["kui"] = *v.kui;
    if (v.kud) s["kud"] = *v.kud;
  }
  write(root, out, header);
}

void write_fuzzy_pid(const fs::path& base, const fs::path& out, const std::optional<fs::path>& wheel,
                     const std::optional<fs::path>& imu_channel, double imu_timeout_ms, const std::string& header) {
  YAML::Node root = load(base);
  repoint_key(root, "vehicle", base, out);
  if (wheel) {
    root["wheel"] = relative_from(*wheel, out);
  } else {
    repoint_key(root, "wheel", base, out);
  }
  YAML::Node outer = root["outer_loop"];
  for (const char* k : {"vx", "vy", "wz"}) repoint_key(outer, k, base, out);
  if (imu_channel) {
    YAML::Node o;
    o["enabled"] = true;
    YAML::Node channels;
    channels.push_back("wz");
    o["channels"] = channels;
    o["wz"] = relative_from(*imu_channel, out);
    o["yaw_rate"] = "imu";
    o["imu"]["timeout_ms"] = imu_timeout_ms;
    root["outer_loop"] = o;
  }
  write(root, out, header);
}

void write_sim(const fs::path& base, const fs::path& out, const std::string& vehicle_yaml,
               const std::optional<fs::path>& scenario_disturbances, std::uint64_t seed, const std::string& header) {
  YAML::Node root = load(base);
  repoint_key(root, "vehicle", base, out);
  repoint_key(root, "drive", base, out);
  root["plant"]["seed"] = seed;
  const YAML::Node vehicle = YAML::Load(vehicle_yaml);
  YAML::Node list;
  list.push_back(vehicle["disturbances"]);
  if (scenario_disturbances) list.push_back(load(*scenario_disturbances));
  root["disturbances"] = list;
  if (vehicle["imu"]) root["imu"] = vehicle["imu"];
  write(root, out, header);
}

}  // namespace chassis::campaign
