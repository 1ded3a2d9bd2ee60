// chassis-campaign's pieces (tools/campaign): the statistics against hand
// calculations, the randomised vehicle (deterministic, inside its ranges,
// the same through the campaign's path and the sim's reader), the written
// configurations read back by the services' own readers, and a small plan
// run twice giving the same numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <numeric>

#include "campaign.hpp"
#include "campaign_report.hpp"
#include "chassis/config/config.hpp"
#include "chassis/control/config.hpp"
#include "chassis/fuzzy/io.hpp"
#include "chassis/fuzzy/transform.hpp"
#include "chassis/testing/process.hpp"
#include "controller_config.hpp"
#include "overlay.hpp"
#include "sim_config.hpp"
#include "stats.hpp"
#include "tune.hpp"
#include "vehicle.hpp"

namespace chassis::campaign {
namespace {

namespace fs = std::filesystem;

TEST(CampaignStats, TheMediansIntervalIsTheExactBinomialOne) {
  // 1..100: P(X <= 39) <= 2.5 % < P(X <= 40) for X ~ Bin(100, 1/2), so the
  // 95 % interval is [x_(40), x_(61)] = [40, 61].
  std::vector<double> v(100);
  std::iota(v.begin(), v.end(), 1.0);
  const auto ci = median_ci(v);
  EXPECT_EQ(ci.n, 100u);
  EXPECT_DOUBLE_EQ(ci.median, 50.5);
  EXPECT_DOUBLE_EQ(ci.lo, 40.0);
  EXPECT_DOUBLE_EQ(ci.hi, 61.0);
  v.push_back(std::nan(""));  // not counted
  EXPECT_EQ(median_ci(v).n, 100u);
  EXPECT_NEAR(binomial_half_cdf(39, 100), 0.0176, 1e-4);
  EXPECT_NEAR(binomial_half_cdf(40, 100), 0.0284, 1e-4);
  EXPECT_TRUE(std::isnan(median_ci({1.0, 2.0, 3.0}).lo));  // too few for 95 %
}

TEST(CampaignStats, WilcoxonSignedRankByHand) {
  // d = a - b: 0.5 1.2 -0.3 2.0 0.8 -1.1 1.5 0.9; ranks of |d|: 2 6 1 8 3 5 7 4.
  // W+ = 2 + 6 + 8 + 3 + 7 + 4 = 30; n = 8: mean 18, variance 8 9 17 / 24 = 51;
  // z = (30 - 18 - 0.5) / sqrt(51) = 1.6103, p = erfc(z / sqrt 2) = 0.1073.
  const std::vector<double> b(8, 10.0);
  std::vector<double> a;
  for (double d : {0.5, 1.2, -0.3, 2.0, 0.8, -1.1, 1.5, 0.9}) a.push_back(10.0 + d);
  const auto r = paired(a, b);
  EXPECT_EQ(r.n, 8u);
  EXPECT_DOUBLE_EQ(r.w_plus, 30.0);
  EXPECT_NEAR(r.z, 1.6103, 1e-4);
  EXPECT_NEAR(r.p, 0.1073, 1e-4);
  EXPECT_DOUBLE_EQ(r.share_a_lower, 2.0 / 8.0);
  EXPECT_NEAR(r.difference.median, 0.85, 1e-12);
  // Identical samples: no evidence at all.
  EXPECT_DOUBLE_EQ(paired(b, b).p, 1.0);
}

TEST(CampaignStats, HolmAdjustsStepDown) {
  // Sorted 0.005, 0.01, 0.03, 0.04 times 4, 3, 2, 1: 0.02, 0.03, 0.06, 0.04 -> monotone 0.06.
  const auto h = holm({0.01, 0.04, 0.03, 0.005});
  EXPECT_NEAR(h[0], 0.03, 1e-15);
  EXPECT_NEAR(h[1], 0.06, 1e-15);
  EXPECT_NEAR(h[2], 0.06, 1e-15);
  EXPECT_NEAR(h[3], 0.02, 1e-15);
}

config::Node ranges() { return config::Node::load_file(testing::source_path("deploy/campaign/vehicles.yaml")); }

sim::Settings shipped_sim() {
  const auto file = fs::path(testing::source_path("deploy/sim/sim.yaml"));
  return sim::read_settings(config::Node::load_file(file), [&](const std::string& p) { return file.parent_path() / p; });
}

TEST(CampaignVehicle, ASeedGivesOneVehicleInsideItsRanges) {
  const auto a = draw_vehicle(ranges(), 17), b = draw_vehicle(ranges(), 17), c = draw_vehicle(ranges(), 18);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    const auto doc = config::Node::parse(draw_vehicle(ranges(), seed), "v.yaml");
    const auto d = doc.at("disturbances");
    const double m = d.at("payload").get<double>("mass_kg");
    EXPECT_GE(m, 0.0);
    EXPECT_LE(m, 1000.0);
    for (double s : d.get<std::array<double, 4>>("wheel_radius_scale")) {
      EXPECT_GE(s, 0.99);
      EXPECT_LE(s, 1.01);
    }
    const int rollers = d.at("roller_ripple").get<int>("rollers");
    EXPECT_GE(rollers, 8);
    EXPECT_LE(rollers, 12);
    doc.mark_used();
    // Every draw is a valid vehicle for the shipped simulator.
    auto s = shipped_sim();
    EXPECT_NO_THROW(apply_vehicle(draw_vehicle(ranges(), seed), "v", s.plant, s.timing)) << seed;
    EXPECT_EQ(s.timing.steps_per_imu, 10);
  }
}

TEST(CampaignOverlay, TheReplaysFilesAreWhatTheCampaignRan) {
  // The sim.yaml a replay writes, read by the sim's own reader, holds the
  // same plant as the campaign's in-memory vehicle; the fuzzy_pid.yaml the
  // same controller, with the gyro loop for an +imu variant.
  const testing::TempDir dir;
  const std::string vehicle = draw_vehicle(ranges(), 1003);
  const auto extra = fs::path(testing::source_path("deploy/campaign/disturbance-line.yaml"));
  write_sim(testing::source_path("deploy/sim/sim.yaml"), fs::path(dir.path()) / "r" / "sim.yaml", vehicle, extra, 1003,
            "test");
  const auto file = fs::path(dir.path()) / "r" / "sim.yaml";
  const auto doc = config::Node::load_file(file);
  const auto replayed = sim::read_settings(doc, [&](const std::string& p) { return file.parent_path() / p; });
  doc.check_all_used();
  auto campaign = shipped_sim();
  campaign.plant.seed = 1003;
  apply_vehicle(vehicle, "v", campaign.plant, campaign.timing);
  apply_disturbances(config::Node::load_file(extra), campaign.plant);
  EXPECT_EQ(replayed.plant.seed, 1003u);
  EXPECT_EQ(replayed.plant.disturbances.payload.mass_kg, campaign.plant.disturbances.payload.mass_kg);
  EXPECT_EQ(replayed.plant.disturbances.wheel_radius_scale, campaign.plant.disturbances.wheel_radius_scale);
  EXPECT_EQ(replayed.plant.disturbances.drives[2].torque_lag_s, campaign.plant.disturbances.drives[2].torque_lag_s);
  EXPECT_TRUE(replayed.plant.disturbances.payload_step.enabled);
  EXPECT_EQ(replayed.plant.chassis.friction_coefficient, campaign.plant.chassis.friction_coefficient);
  EXPECT_EQ(replayed.plant.chassis.slip_stiffness, campaign.plant.chassis.slip_stiffness);
  ASSERT_EQ(replayed.plant.chassis.ground.patches.size(), 1u);
  EXPECT_EQ(replayed.plant.chassis.ground.patches[0].friction_coefficient, 0.1);
  EXPECT_EQ(replayed.plant.imu.gyro_bias_radps, campaign.plant.imu.gyro_bias_radps);
  EXPECT_EQ(replayed.timing.steps_per_imu, campaign.timing.steps_per_imu);

  const auto pid = fs::path(dir.path()) / "r" / "fuzzy_pid.yaml";
  write_fuzzy_pid(testing::source_path("deploy/config/fuzzy_pid_fixed.yaml"), pid, std::nullopt,
                  fs::path(testing::source_path("deploy/control/body_yaw_rate_pid.yaml")), 25.0, "test");
  const auto pdoc = config::Node::load_file(pid);
  const auto cc = fuzzy_pid::read_controller_config(
      pdoc, [&](const std::string& p) { return pid.parent_path() / p; }, 14.0);
  EXPECT_TRUE(cc.outer_loop);
  EXPECT_EQ(cc.yaw_rate.source, fuzzy_pid::YawRateSource::Imu);
  EXPECT_EQ(cc.body_channels, (std::array<bool, 3>{false, false, true}));
  ASSERT_TRUE(cc.tuning);
  EXPECT_EQ(*cc.tuning, control::TuningMode::Fixed);

  const auto channel = fs::path(dir.path()) / "c" / "wheel.yaml";
  write_channel(testing::source_path("deploy/control/wheel_speed_pid.yaml"), channel,
                {1.5, 5.0, 0.01, 0.5, 0.2, 0.25, 0.8, 0.004}, "test");
  const auto ch = control::read_channel_config(config::Node::load_file(channel));
  EXPECT_EQ(ch.base.kp, 1.5);
  EXPECT_EQ(ch.base.ki, 5.0);
  EXPECT_EQ(ch.fuzzy.ke, 0.5);
  EXPECT_EQ(ch.fuzzy.kud, 0.004);
}

TEST(CampaignFuzzy, TheScalingFoldedIntoTheRuleBaseGivesTheSameGainChanges) {
  // The tuned rule base is exported in physical units: inputs |e| (not
  // ke |e|), outputs the gain changes (not their universe's units).
  auto spec = fuzzy::load_file(testing::source_path("deploy/control/fuzzy_pid_rules.yaml"));
  for (auto& o : spec.outputs) o.defuzzifier = fuzzy::Defuzzifier::Centroid;
  const double ke = 0.75, kec = 0.15, ku[3] = {0.3, 1.0, 0.005};
  const double in_f[2] = {1.0 / ke, 1.0 / kec};
  const auto phys = fuzzy::rescaled(spec, in_f, ku);
  fuzzy::Engine a(spec), b(phys);
  double out_a[3], out_b[3];
  for (double e : {0.0, 0.4, 1.7, 3.9, 10.0}) {
    for (double r : {0.0, 2.0, 9.0, 30.0}) {
      const double in_a[2] = {ke * e, kec * r}, in_b[2] = {e, r};
      a.evaluate(in_a, out_a);
      b.evaluate(in_b, out_b);
      for (int o = 0; o < 3; ++o) EXPECT_NEAR(out_b[o], ku[o] * out_a[o], 1e-12 * (1.0 + std::abs(out_b[o])));
    }
  }
  // And the .fis writer reads back to the same engine (but for what .fis
  // cannot say: its resolution and default).
  auto back = fuzzy::parse_fis(fuzzy::to_fis(phys), "x.fis");
  for (std::size_t o = 0; o < back.outputs.size(); ++o) {
    back.outputs[o].resolution = phys.outputs[o].resolution;
    back.outputs[o].default_value = phys.outputs[o].default_value;
  }
  back.name = phys.name;
  back.description = phys.description;
  EXPECT_EQ(back.inputs, phys.inputs);
  EXPECT_EQ(back.outputs, phys.outputs);
  EXPECT_EQ(back.rules.size(), phys.rules.size());
}

TEST(CampaignFuzzy, AnFllDefaultNanNeedsTheConfiguredSubstitute) {
  const std::string fll = R"(Engine: t
InputVariable: e
  range: 0 1
  term: S Triangle 0 0 1
OutputVariable: u
  range: 0 1
  defuzzifier: Centroid 100
  default: nan
  term: L Triangle 0 0 1
RuleBlock: r
  conjunction: Minimum
  rule: if e is S then u is L
)";
  try {
    (void)fuzzy::parse_fll(fll, "t.fll");
    FAIL() << "accepted default: nan without a substitute";
  } catch (const config::Error& e) {
    EXPECT_NE(std::string(e.what()).find("t.fll:8"), std::string::npos) << e.what();
  }
  fuzzy::LoadReport report;
  const auto spec = fuzzy::parse_fll(fll, "t.fll", {.no_rule_default = 0.25}, &report);
  EXPECT_EQ(spec.outputs[0].default_value, 0.25);
  ASSERT_EQ(report.substituted.size(), 1u);
  EXPECT_EQ(report.substituted[0], "u");
  // No `default:` at all is fuzzylite's nan too.
  std::string none = fll;
  none.erase(none.find("  default: nan\n"), 15);
  EXPECT_THROW((void)fuzzy::parse_fll(none, "t.fll"), config::Error);
  EXPECT_EQ(fuzzy::parse_fll(none, "t.fll", {.no_rule_default = 0.0}).outputs[0].default_value, 0.0);
  // An infinite default is never a substitute's to fix.
  std::string inf = fll;
  inf.replace(inf.find("nan"), 3, "inf");
  EXPECT_THROW((void)fuzzy::parse_fll(inf, "t.fll", {.no_rule_default = 0.0}), config::Error);
}

TEST(CampaignRun, ASmallPlanGivesTheSameNumbersTwiceAndOnAnyThreadCount) {
  const auto c = read_config(testing::source_path("deploy/campaign/campaign.yaml"));
  std::size_t s31 = 0, fixed = 0, fuzzy_imu = 0;
  for (std::size_t i = 0; i < c.scenarios.size(); ++i) {
    if (c.scenarios[i].name == "3.1") s31 = i;
  }
  for (std::size_t i = 0; i < c.controllers.size(); ++i) {
    if (c.controllers[i].name == "fixed") fixed = i;
    if (c.controllers[i].name == "fuzzy+imu") fuzzy_imu = i;
  }
  const Plan plan{{1001, 1002}, {s31}, {fixed, fuzzy_imu}};
  const auto one = run_plan(c, plan, 1, {});
  const auto two = run_plan(c, plan, 2, {});
  ASSERT_EQ(one.size(), 4u);
  ASSERT_EQ(two.size(), 4u);
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_TRUE(one[i].error.empty()) << one[i].error;
    ASSERT_EQ(one[i].metrics.size(), two[i].metrics.size());
    for (std::size_t m = 0; m < one[i].metrics.size(); ++m) {
      EXPECT_TRUE(std::isfinite(one[i].metrics[m].value)) << one[i].metrics[m].name;
      EXPECT_EQ(one[i].metrics[m].value, two[i].metrics[m].value) << one[i].metrics[m].name;
    }
  }
  // Different vehicles are different.
  EXPECT_NE(one[0].metrics[2].value, one[2].metrics[2].value);
}

// The report's header counts what the results hold, not the campaign file:
// a run of two of its four scenarios and one of its controllers says so.
TEST(CampaignReport, TheHeaderCountsTheScenariosAndControllersThatRan) {
  const auto c = read_config(testing::source_path("deploy/campaign/campaign.yaml"));
  ASSERT_GT(c.scenarios.size(), 2u);
  ASSERT_GT(c.controllers.size(), 1u);
  const std::string a = c.scenarios[0].name, b = c.scenarios[1].name, k = c.controllers[0].name;
  std::vector<ResultRow> rows;
  for (std::uint64_t seed : {1001u, 1002u, 1003u}) {
    rows.push_back({seed, a, k, "m1", 1.0 + static_cast<double>(seed % 7)});
    rows.push_back({seed, b, k, "m1", 2.0 + static_cast<double>(seed % 5)});
  }
  const testing::TempDir dir;
  ReportInfo info;
  info.command = "test";
  const auto md = write_campaign_report(dir.path(), c, rows, info);
  std::ifstream in(md);
  std::ostringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("3 vehicles (seeds 1001–1003"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find(", 2 scenarios, 1 controllers: 6 metric values."), std::string::npos) << text.str();
}

}  // namespace
}  // namespace chassis::campaign
