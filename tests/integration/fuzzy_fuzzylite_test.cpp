// Cross-check against fuzzylite, the independent reference: its command-line
// program evaluates (a) our engine exported to FLL and (b) the original FLL
// and .fis files our readers import, on the same inputs as we do. fuzzylite is
// GPL: the test runs the program and never links the library.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "chassis/fuzzy/engine.hpp"
#include "chassis/fuzzy/io.hpp"
#include "chassis/testing/process.hpp"

namespace chassis::fuzzy {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kData = CHASSIS_SOURCE_DIR "/tests/data/fuzzy/";
const std::string kRules = CHASSIS_SOURCE_DIR "/deploy/control/fuzzy_pid_rules.yaml";

std::string find_fuzzylite() {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const fs::path p = fs::path(dir) / "fuzzylite";
    if (!dir.empty() && ::access(p.c_str(), X_OK) == 0) return p.string();
  }
  return {};
}

class FuzzyliteCrossCheck : public ::testing::Test {
 protected:
  void SetUp() override {
    fuzzylite_ = find_fuzzylite();
    if (fuzzylite_.empty()) {
      GTEST_SKIP() << "the fuzzylite program is not on PATH (Debian package 'fuzzylite'): nothing to compare against";
    }
    dir_ = fs::temp_directory_path() /
           ("chassis_fuzzylite_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  // Random rows inside every input's range, plus every corner and every
  // term breakpoint along each axis — where the piecewise-linear pieces meet.
  std::vector<std::vector<double>> inputs(const EngineSpec& s, int random_rows) const {
    std::vector<std::vector<double>> rows;
    std::mt19937_64 rng(2013);
    for (int r = 0; r < random_rows; ++r) {
      std::vector<double> row;
      for (const auto& v : s.inputs) row.push_back(std::uniform_real_distribution<double>(v.min, v.max)(rng));
      rows.push_back(row);
    }
    for (std::size_t i = 0; i < s.inputs.size(); ++i) {
      std::vector<double> at = {s.inputs[i].min, s.inputs[i].max};
      for (const auto& t : s.inputs[i].terms) {
        for (double p : t.mf.parameters()) {
          if (p >= s.inputs[i].min && p <= s.inputs[i].max) at.push_back(p);
        }
      }
      for (double x : at) {
        std::vector<double> row;
        for (const auto& v : s.inputs) row.push_back(0.5 * (v.min + v.max));
        row[i] = x;
        rows.push_back(row);
      }
    }
    return rows;
  }

  // Runs `fuzzylite -i engine -of fld -d inputs` and returns its output rows.
  std::vector<std::vector<double>> run_fuzzylite(const fs::path& engine, const std::string& format,
                                                 const std::vector<std::vector<double>>& rows, std::size_t n_out) {
    const fs::path in = dir_ / "inputs.fld", out = dir_ / "outputs.fld";
    {
      std::ofstream f(in);
      f.precision(17);
      for (const auto& r : rows) {
        for (std::size_t i = 0; i < r.size(); ++i) f << (i ? " " : "") << r[i];
        f << "\n";
      }
    }
    testing::Process p({fuzzylite_, "-i", engine.string(), "-if", format, "-of", "fld", "-d", in.string(), "-o",
                        out.string(), "-decimals", "12", "-dheader", "false", "-dinputs", "false"});
    const int rc = p.wait(60s);
    EXPECT_EQ(rc, 0) << p.command() << "\n" << p.output();
    std::vector<std::vector<double>> result;
    std::ifstream f(out);
    std::string line;
    while (std::getline(f, line)) {
      std::istringstream ss(line);
      std::vector<double> v;
      std::string tok;
      while (ss >> tok) v.push_back(tok == "nan" || tok == "-nan" ? std::nan("") : std::stod(tok));
      if (v.empty()) continue;
      EXPECT_EQ(v.size(), n_out) << line;
      result.push_back(v);
    }
    EXPECT_EQ(result.size(), rows.size()) << p.output();
    return result;
  }

  // Largest |ours - fuzzylite| as a fraction of each output's range; rows
  // where no rule fires (fuzzylite: nan) must be NoRuleFired for us too.
  std::vector<double> compare(const EngineSpec& spec, const std::vector<std::vector<double>>& rows,
                              const std::vector<std::vector<double>>& theirs) {
    Engine e(spec);
    std::vector<double> worst(spec.outputs.size(), 0.0), ours(spec.outputs.size());
    for (std::size_t r = 0; r < rows.size() && r < theirs.size(); ++r) {
      const auto status = e.evaluate(rows[r], ours);
      for (std::size_t o = 0; o < ours.size(); ++o) {
        if (std::isnan(theirs[r][o])) {
          EXPECT_EQ(status, Engine::Status::NoRuleFired) << "row " << r;
          continue;
        }
        const double rel = std::abs(ours[o] - theirs[r][o]) / (spec.outputs[o].max - spec.outputs[o].min);
        worst[o] = std::max(worst[o], rel);
      }
    }
    return worst;
  }

  std::string fuzzylite_;
  fs::path dir_;
};

// The acceptance check: the shipped rule base, standard-centroid mode,
// exported to FLL at our resolution, on 1000 random inputs and the edges.
TEST_F(FuzzyliteCrossCheck, ShippedRuleBaseAgreesWithinATenthOfAPercent) {
  EngineSpec spec = load_file(kRules);
  for (auto& o : spec.outputs) o.defuzzifier = Defuzzifier::Centroid;
  const fs::path fll = dir_ / "engine.fll";
  std::ofstream(fll) << to_fll(spec);
  const auto rows = inputs(spec, 1000);
  ASSERT_GE(rows.size(), 1000u);
  const auto theirs = run_fuzzylite(fll, "fll", rows, spec.outputs.size());
  const auto worst = compare(spec, rows, theirs);
  for (std::size_t o = 0; o < worst.size(); ++o) {
    EXPECT_LE(worst[o], 1e-3) << spec.outputs[o].name;
    std::printf("%s: max |ours - fuzzylite| = %.3g of its range over %zu inputs\n", spec.outputs[o].name.c_str(),
                worst[o], rows.size());
  }
}

// Our readers against fuzzylite's, on the original files.
TEST_F(FuzzyliteCrossCheck, HandWrittenFllFileAgrees) {
  const EngineSpec spec = load_file(kData + "heater.fll");
  const auto rows = inputs(spec, 1000);
  const auto worst = compare(spec, rows, run_fuzzylite(kData + "heater.fll", "fll", rows, 1));
  EXPECT_LE(worst[0], 1e-3);
  std::printf("heater.fll: max deviation %.3g of the range\n", worst[0]);
}

TEST_F(FuzzyliteCrossCheck, MatlabFisFileAgrees) {
  EngineSpec spec = load_file(kData + "pid_gains.fis");
  // fuzzylite's .fis importer samples 100 points (Centroid 100) where ours
  // takes MATLAB's 101: compare like with like.
  for (auto& o : spec.outputs) o.resolution = 100;
  const auto rows = inputs(spec, 1000);
  const auto worst = compare(spec, rows, run_fuzzylite(kData + "pid_gains.fis", "fis", rows, 3));
  for (std::size_t o = 0; o < worst.size(); ++o) {
    EXPECT_LE(worst[o], 1e-3) << spec.outputs[o].name;
    std::printf("pid_gains.fis %s: max deviation %.3g of the range\n", spec.outputs[o].name.c_str(), worst[o]);
  }
}


// The tuned wheel channel's rule base as chassis-campaign tune writes it
// (docs/campaign/tuning/wheel_speed_fuzzy_tuned.fll and .fis, from the run of
// docs/campaign.md: the scaling folded
// into the universes): fuzzylite loads both and agrees with our engine on
// them. The .fis carries no default (fuzzylite takes nan); its FLL as
// fuzzylite exports it must load in our reader given a substitute.
TEST_F(FuzzyliteCrossCheck, TunedRuleBaseExportsLoadInFuzzyliteAndAgree) {
  const std::string fll = CHASSIS_SOURCE_DIR "/docs/campaign/tuning/wheel_speed_fuzzy_tuned.fll";
  const std::string fis = CHASSIS_SOURCE_DIR "/docs/campaign/tuning/wheel_speed_fuzzy_tuned.fis";
  ASSERT_TRUE(fs::exists(fll)) << fll << ": written by chassis-campaign tune (docs/campaign.md)";
  ASSERT_TRUE(fs::exists(fis)) << fis;
  const EngineSpec spec = load_file(fll);
  const auto rows = inputs(spec, 1000);
  const auto worst = compare(spec, rows, run_fuzzylite(fll, "fll", rows, spec.outputs.size()));
  for (std::size_t o = 0; o < worst.size(); ++o) {
    EXPECT_LE(worst[o], 1e-3) << spec.outputs[o].name;
    std::printf("tuned .fll %s: max |ours - fuzzylite| = %.3g of its range\n", spec.outputs[o].name.c_str(), worst[o]);
  }
  // The .fis through fuzzylite's own .fis importer (100 points, as above).
  EngineSpec from_fis = load_file(fis);
  for (auto& o : from_fis.outputs) o.resolution = 100;
  const auto worst_fis = compare(from_fis, rows, run_fuzzylite(fis, "fis", rows, spec.outputs.size()));
  for (std::size_t o = 0; o < worst_fis.size(); ++o) {
    EXPECT_LE(worst_fis[o], 1e-3) << from_fis.outputs[o].name;
    std::printf("tuned .fis %s: max |ours - fuzzylite| = %.3g of its range\n", from_fis.outputs[o].name.c_str(),
                worst_fis[o]);
  }
  // fuzzylite's FLL of the .fis says `default: nan`, as its exports do.
  const fs::path converted = dir_ / "converted.fll";
  testing::Process p({fuzzylite_, "-i", fis, "-if", "fis", "-of", "fll", "-o", converted.string()});
  ASSERT_EQ(p.wait(60s), 0) << p.output();
  std::ifstream in(converted);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_NE(text.find("default: nan"), std::string::npos) << text;
  EXPECT_THROW(parse_fll(text, converted.string()), config::Error);
  LoadReport report;
  const EngineSpec loaded = parse_fll(text, converted.string(), {.no_rule_default = 0.0}, &report);
  EXPECT_EQ(report.substituted.size(), loaded.outputs.size());
  for (const auto& o : loaded.outputs) EXPECT_EQ(o.default_value, 0.0);
  const auto worst_nan = compare(loaded, rows, run_fuzzylite(converted, "fll", rows, spec.outputs.size()));
  for (double w : worst_nan) EXPECT_LE(w, 1e-3);
}

}  // namespace
}  // namespace chassis::fuzzy
