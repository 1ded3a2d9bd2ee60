// DDS Security keystores for tests, provisioned at run time with the
// project's own chassis-security (nothing secret is committed).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "chassis/testing/process.hpp"

namespace chassis::testing {

class Keystore {
 public:
  // `chassis-security provision DEPLOYMENT -o <temp>/keystore ARGS...`;
  // throws std::runtime_error with its output when it fails.
  explicit Keystore(const std::string& deployment, const std::vector<std::string>& args = {});

  [[nodiscard]] const std::string& path() const { return path_; }
  // The identity directory of `name` ("<who>@<host>").
  [[nodiscard]] std::string identity(const std::string& name) const;
  // `chassis-security add`: an identity of the test's own.
  void add(const std::string& name, const std::vector<std::string>& publish, const std::vector<std::string>& subscribe);
  // Runs chassis-security with `args`; its exit code, output into `out`.
  int run(const std::vector<std::string>& args, std::string* out = nullptr) const;
  // Environment for a child process running as `name`: `base` (e.g. a
  // DdsIsolation's) and CHASSIS_DDS_SECURITY.
  [[nodiscard]] std::map<std::string, std::string> env(const std::string& name,
                                                       std::map<std::string, std::string> base = {}) const;

 private:
  TempDir dir_;
  std::string path_;
};

}  // namespace chassis::testing
