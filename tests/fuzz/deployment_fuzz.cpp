// Fuzz target: deployment files (chassis-launch, docs/deployment.md). The
// input is written as a deployment file into a scratch folder that links to
// deploy/'s folders (so the files it names resolve as the shipped
// deployments' do), loaded as the launcher loads one, and
// for every host the plan's pieces a launch builds from it: the service
// command lines and the DDS settings. A refusal is a config::Error or the
// launcher's std::runtime_error (an unknown host, a missing file); anything
// else is a finding.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>

#include <stdlib.h>

#include "deployment.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace chassis;
  namespace fs = std::filesystem;
  struct Scratch {
    fs::path dir;
    Scratch() {
      char tmpl[] = "/tmp/deployment_fuzz_XXXXXX";
      dir = ::mkdtemp(tmpl);
      for (const auto& e : fs::directory_iterator(fs::path(CHASSIS_SOURCE_DIR) / "deploy")) {
        if (e.is_directory()) fs::create_directory_symlink(e.path(), dir / e.path().filename());
      }
    }
    ~Scratch() {
      std::error_code ec;
      fs::remove_all(dir, ec);  // the links, not what they point at
    }
  };
  static const Scratch scratch;
  static fuzz::MemFile file((scratch.dir / "fuzz.yaml").string(), 0);
  static const fs::path bin = fs::path(CHASSIS_SOURCE_DIR) / "build" / "bin";
  file.write(data, size);
  try {
    const auto d = launcher::load_deployment(file.path(), bin);
    for (const auto& h : d.hosts) {
      (void)launcher::select_host(d, h.name);
      (void)d.dds_for_host(h.name);
      for (const auto* s : d.services_on(h.name)) {
        (void)launcher::command_line(*s);
        (void)d.dds_for(*s);
      }
    }
  } catch (const std::runtime_error&) {  // config::Error is one
  }
  return 0;
}
