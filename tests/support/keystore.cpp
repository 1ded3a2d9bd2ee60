#include "chassis/testing/keystore.hpp"

#include <filesystem>
#include <stdexcept>

namespace chassis::testing {

Keystore::Keystore(const std::string& deployment, const std::vector<std::string>& args)
    : path_(dir_.path() + "/keystore") {
  std::vector<std::string> a{"provision", deployment, "-o", path_};
  a.insert(a.end(), args.begin(), args.end());
  std::string out;
  if (run(a, &out) != 0) throw std::runtime_error("chassis-security provision failed:\n" + out);
}

std::string Keystore::identity(const std::string& name) const {
  const auto at = name.find('@');
  return path_ + "/" + name.substr(at + 1) + "/" + name;
}

void Keystore::add(const std::string& name, const std::vector<std::string>& publish,
                   const std::vector<std::string>& subscribe) {
  std::vector<std::string> a{"add", path_, name};
  for (const auto& t : publish) a.insert(a.end(), {"--publish", t});
  for (const auto& t : subscribe) a.insert(a.end(), {"--subscribe", t});
  std::string out;
  if (run(a, &out) != 0) throw std::runtime_error("chassis-security add failed:\n" + out);
}

int Keystore::run(const std::vector<std::string>& args, std::string* out) const {
  std::vector<std::string> argv{bin("chassis-security")};
  argv.insert(argv.end(), args.begin(), args.end());
  Process p(argv);
  const int rc = p.wait(60s);
  if (out != nullptr) *out = p.output();
  return rc;
}

std::map<std::string, std::string> Keystore::env(const std::string& name, std::map<std::string, std::string> base) const {
  base["CHASSIS_DDS_SECURITY"] = identity(name);
  return base;
}

}  // namespace chassis::testing
