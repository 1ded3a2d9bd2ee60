// Fuzz target: fuzzy engines as fuzzylite FLL and MATLAB .fis text. The input
// goes to both importers; whatever one accepts is compiled into an Engine,
// evaluated at the corners and the middle of its input universes, and
// written back as FLL. A refusal is a config::Error (the importers) or a
// std::invalid_argument (an engine the compiler or the FLL writer refuses);
// anything else is a finding. Seeds: tests/data/fuzzy, and the shipped rule
// base (deploy/control) written as FLL.
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "chassis/fuzzy/engine.hpp"
#include "chassis/fuzzy/io.hpp"
#include "fuzz_support.hpp"

namespace {

using namespace chassis;

void exercise(const fuzzy::EngineSpec& spec) {
  try {
    fuzzy::Engine engine(spec);
    std::vector<double> in(engine.input_count()), out(engine.output_count());
    for (int corner = 0; corner < 3; ++corner) {
      for (std::size_t i = 0; i < in.size(); ++i) {
        const auto& v = spec.inputs[i];
        in[i] = corner == 0 ? v.min : corner == 1 ? v.max : 0.5 * (v.min + v.max);
      }
      (void)engine.evaluate(in, out);
    }
  } catch (const std::invalid_argument&) {
  }
  try {
    fuzzy::EngineSpec centroid = spec;
    for (auto& o : centroid.outputs) o.defuzzifier = fuzzy::Defuzzifier::Centroid;
    (void)fuzzy::to_fll(centroid);
  } catch (const std::invalid_argument&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    exercise(fuzzy::parse_fll(text, "fuzz.fll"));
  } catch (const config::Error&) {
  }
  try {
    exercise(fuzzy::parse_fis(text, "fuzz.fis"));
  } catch (const config::Error&) {
  }
  return 0;
}

extern "C" void chassis_fuzz_write_seeds(const char* dir) {
  auto spec = fuzzy::load_file(std::string(CHASSIS_SOURCE_DIR) + "/deploy/control/fuzzy_pid_rules.yaml");
  for (auto& o : spec.outputs) o.defuzzifier = fuzzy::Defuzzifier::Centroid;
  std::ofstream(std::string(dir) + "/fuzzy_pid_rules.fll") << fuzzy::to_fll(spec);
}
