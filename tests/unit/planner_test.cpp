// The planner's pieces: the limit shaper, path geometry, the path follower in
// closed loop with an ideal vehicle, and the planner's modes and stops.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numbers>

#include "chassis/config/config.hpp"
#include "chassis/kinematics/pose.hpp"
#include "chassis/testing/process.hpp"
#include "follower.hpp"
#include "path.hpp"
#include "planner.hpp"
#include "shaper.hpp"

namespace chassis::planner {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDt = 0.02;
constexpr std::int64_t kDtNs = 20'000'000;

AxisLimits axis(double v, double a, double d, double j) { return {v, a, d, j}; }

// ---- shaper ---------------------------------------------------------------

TEST(AxisShaper, StepRespectsAccelerationAndJerkAndArrivesWithoutOvershoot) {
  AxisShaper s(axis(2.0, 0.5, 1.0, 2.0));
  double prev_a = 0;
  double t_arrive = -1;
  for (int k = 1; k <= 500; ++k) {
    s.step(1.0, 0.0, kDt);
    EXPECT_LE(s.velocity(), 1.0 + 1e-12) << "overshoot at step " << k;
    EXPECT_LE(std::abs(s.acceleration()), 0.5 + 1e-12);
    EXPECT_LE(std::abs(s.acceleration() - prev_a) / kDt, 2.0 * (1 + 1e-9)) << "jerk at step " << k;
    prev_a = s.acceleration();
    if (t_arrive < 0 && s.velocity() == 1.0) t_arrive = k * kDt;
  }
  // Time-optimal with a jerk limit: v/a + a/j = 1/0.5 + 0.5/2 = 2.25 s.
  ASSERT_GT(t_arrive, 0);
  EXPECT_GE(t_arrive, 2.25 - kDt);
  EXPECT_LE(t_arrive, 2.25 + 0.3);
  EXPECT_EQ(s.acceleration(), 0.0);
}

TEST(AxisShaper, AFeasibleInputPassesUnchanged) {
  // What one shaper makes is within the limits, so a second one with the
  // same limits must reproduce it exactly: shapers cascade without lag.
  const auto l = axis(2.0, 0.6, 0.9, 1.5);
  AxisShaper first(l), second(l);
  double max_diff = 0;
  for (int k = 0; k < 2000; ++k) {
    const double target = (k / 300) % 2 == 0 ? 1.2 : -0.7;  // square wave
    first.step(target, 0.0, kDt);
    second.step(first.velocity(), first.acceleration(), kDt);
    max_diff = std::max(max_diff, std::abs(first.velocity() - second.velocity()));
  }
  EXPECT_LT(max_diff, 1e-9);
}

TEST(AxisShaper, ANoisyStickDoesNotPushTheOutputPastIt) {
  // A real stick held at full deflection reads a little below it, with
  // noise (tests/data/evdev): the output may follow the noise, not overshoot.
  AxisShaper s(axis(2.0, 0.5, 1.0, 2.0));
  std::uint64_t x = 12345;
  double vmax = 0;
  for (int k = 0; k < 500; ++k) {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    const double noise = static_cast<double>(x >> 11) / 9007199254740992.0;  // [0, 1)
    s.step(0.5 - 0.0025 * noise, 0.0, kDt);
    vmax = std::max(vmax, s.velocity());
  }
  EXPECT_LE(vmax, 0.5 + 1e-3);
}

TEST(AxisShaper, StopWithoutJerkLimitBrakesAtTheDecelerationLimit) {
  AxisShaper s(axis(2.0, 0.5, 1.0, 2.0));
  s.reset(1.5);
  int steps = 0;
  double prev = s.velocity();
  while (s.velocity() > 0 && steps < 1000) {
    s.step(0.0, 0.0, kDt, false);
    ++steps;
    if (s.velocity() > 0) {
      EXPECT_NEAR(prev - s.velocity(), 1.0 * kDt, 1e-12) << "step " << steps;
    }
    EXPECT_GE(s.velocity(), 0.0);
    prev = s.velocity();
  }
  EXPECT_NEAR(steps * kDt, 1.5 / 1.0, kDt + 1e-9);
  EXPECT_TRUE(s.at_rest());
}

TEST(AxisShaper, ReversalUsesDecelerationThenAcceleration) {
  AxisShaper s(axis(2.0, 0.4, 1.0, 100.0));
  s.reset(1.0);
  for (int k = 0; k < 1000; ++k) {
    const double v = s.velocity();
    s.step(-1.0, 0.0, kDt);
    if (v > 0.05) {
      EXPECT_GE(s.acceleration(), -1.0 - 1e-12);
    }
    if (v < -0.05) {
      EXPECT_GE(s.acceleration(), -0.4 - 1e-12) << "accelerating backwards faster than the limit";
    }
  }
  EXPECT_DOUBLE_EQ(s.velocity(), -1.0);
}

TEST(AxisShaper, SpeedLimitClampsTheTarget) {
  AxisShaper s(axis(0.8, 1.0, 1.0, 10.0));
  for (int k = 0; k < 500; ++k) s.step(5.0, 0.0, kDt);
  EXPECT_DOUBLE_EQ(s.velocity(), 0.8);
}

TEST(AxisShaper, LimitsAlongADirectionRespectBothAxes) {
  const auto x = axis(2.0, 1.0, 2.0, 4.0), y = axis(1.0, 0.5, 1.0, 2.0);
  const double c = std::cos(kPi / 6), s = std::sin(kPi / 6);
  const auto l = limits_along(x, y, c, s);
  EXPECT_NEAR(l.speed, std::min(2.0 / c, 1.0 / s), 1e-12);
  EXPECT_NEAR(l.accel, std::min(1.0 / c, 0.5 / s), 1e-12);
  const auto straight = limits_along(x, y, 1.0, 0.0);
  EXPECT_DOUBLE_EQ(straight.speed, 2.0);
  EXPECT_DOUBLE_EQ(straight.jerk, 4.0);
}

// ---- paths ----------------------------------------------------------------

TEST(Path, LineArcAndSineHaveTheirLengthsAndCurvatures) {
  PathBuilder line;
  line.line(10.0);
  EXPECT_NEAR(line.finish().back().s_m, 10.0, 1e-9);

  PathBuilder circle;
  circle.arc(3.0, 2 * kPi);
  const auto c = circle.finish();
  EXPECT_NEAR(c.back().s_m, 6 * kPi, 1e-3);
  EXPECT_NEAR(c.back().x_m, 0.0, 1e-9);
  EXPECT_NEAR(c.back().y_m, 0.0, 1e-9);
  EXPECT_NEAR(c[c.size() / 4].y_m, 3.0 - 3.0 * std::cos(kPi / 2), 0.05);
  EXPECT_DOUBLE_EQ(c[10].curvature_1pm, 1.0 / 3.0);

  // §3.5 first period: y = 2 sin(pi x / 6), x in [0, 12].
  PathBuilder snake;
  snake.sine(2.0, 12.0, 12.0);
  const auto s = snake.finish();
  double expected = 0;  // arc length, by a fine midpoint sum
  const double k = kPi / 6;
  for (int i = 0; i < 120000; ++i) {
    const double x = (i + 0.5) * 1e-4;
    expected += std::sqrt(1 + std::pow(2 * k * std::cos(k * x), 2)) * 1e-4;
  }
  EXPECT_NEAR(s.back().s_m, expected, 2e-3);
  EXPECT_NEAR(s.back().x_m, 12.0, 1e-9);
  EXPECT_NEAR(s.back().y_m, 0.0, 1e-9);
  // At the crest x = 3: y = 2, slope 0, curvature -A k^2.
  const auto crest = std::min_element(s.begin(), s.end(), [](auto& a, auto& b) { return std::abs(a.x_m - 3) < std::abs(b.x_m - 3); });
  EXPECT_NEAR(crest->y_m, 2.0, 1e-3);
  EXPECT_NEAR(crest->curvature_1pm, -2 * k * k, 1e-3);
  EXPECT_NEAR(crest->heading_rad, 0.0, 2e-3);
}

TEST(Path, TwoSinePeriodsStayOnOneAxis) {
  PathBuilder b;
  b.sine(2.0, 12.0, 12.0);
  b.sine(2.0, 20.0, 20.0);
  const auto s = b.finish();
  EXPECT_NEAR(s.back().x_m, 32.0, 1e-9);
  EXPECT_NEAR(s.back().y_m, 0.0, 1e-9);
  // x = 17 is the second period's crest: 2 sin(pi (17 - 12) / 10) = 2.
  const auto crest = std::min_element(s.begin(), s.end(), [](auto& a, auto& b) { return std::abs(a.x_m - 17) < std::abs(b.x_m - 17); });
  EXPECT_NEAR(crest->y_m, 2.0, 1e-3);
}

TEST(Path, WaypointCornersAreRoundedAndTheHeadingIsContinuous) {
  PathBuilder b;
  b.waypoints({{{4, 0}}, {{4, 4}}, {{0, 4}}}, 1.0);
  const auto s = b.finish();
  // Two quarter circles of radius 1 replace two corners: 12 - 4 + pi.
  EXPECT_NEAR(s.back().s_m, 12.0 - 4.0 + kPi, 1e-3);
  EXPECT_NEAR(s.back().x_m, 0.0, 1e-9);
  EXPECT_NEAR(s.back().y_m, 4.0, 1e-9);
  EXPECT_NEAR(s.back().heading_rad, kPi, 1e-9);
  double max_step = 0, max_k = 0;
  for (std::size_t i = 1; i < s.size(); ++i) {
    max_step = std::max(max_step, std::abs(s[i].heading_rad - s[i - 1].heading_rad));
    max_k = std::max(max_k, std::abs(s[i].curvature_1pm));
  }
  EXPECT_LT(max_step, 0.03);  // 2 cm on a 1 m radius
  EXPECT_DOUBLE_EQ(max_k, 1.0);
  // The corner's midpoint lies r (sqrt 2 - 1) inside the corner (4, 0).
  double closest = 1e9;
  for (const auto& p : s) closest = std::min(closest, std::hypot(p.x_m - 4, p.y_m));
  EXPECT_NEAR(closest, std::sqrt(2.0) - 1.0, 2e-3);
  EXPECT_THROW(PathBuilder().waypoints({{{1, 0}}, {{0, 0}}}, 0.5), std::invalid_argument);
}

TEST(Path, ProjectionFollowsARepeatedCircleInOrder) {
  PathBuilder b;
  b.arc(3.0, 4 * kPi);  // twice round
  PathTrack t(b.finish(), {});
  double s = 0;
  for (int i = 1; i <= 400; ++i) {
    const double phi = 4 * kPi * i / 400;
    const auto p = t.project(3 * std::sin(phi), 3 - 3 * std::cos(phi) + 0.1);
    EXPECT_GE(p.point.s_m, s - 1e-9) << "jumped back at " << i;
    s = p.point.s_m;
  }
  EXPECT_NEAR(s, 12 * kPi, 0.05);
}

TEST(Path, ProjectionGivesTheSignedLateralError) {
  PathBuilder b;
  b.line(10.0);
  PathTrack t(b.finish(), {1.0, 2.0, kPi / 2});  // placed at (1, 2) heading +y
  const auto p = t.project(0.7, 5.0);            // 0.3 m to the left of the path
  EXPECT_NEAR(p.lateral_m, 0.3, 1e-9);
  EXPECT_NEAR(p.point.s_m, 3.0, 1e-9);
  EXPECT_NEAR(p.point.heading_rad, kPi / 2, 1e-12);
}

config::Node parse(std::string_view yaml) { return config::Node::parse(yaml, "paths.yaml"); }

TEST(Path, FileErrorsNameTheLineAndKey) {
  auto expect_error = [](std::string_view yaml, std::string_view needle) {
    try {
      load_paths(parse(yaml));
      ADD_FAILURE() << "accepted:\n" << yaml;
    } catch (const config::Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  // In odometry coordinates there is nothing to turn.
  expect_error("paths:\n  a:\n    speed_mps: 1\n    anchor: odometry\n    align: start_tangent\n    segments:\n"
               "      - line: {length_m: 1}\n",
               "paths.a.align: a path in odometry coordinates");
  expect_error("paths:\n  a:\n    speed_mps: 1\n    segments:\n      - spiral: {turns: 2}\n",
               "paths.yaml:5: paths.a.segments[0]: unknown segment 'spiral'");
  expect_error("paths:\n  a:\n    speed_mps: 1\n    segments:\n      - {line: {length_m: 1}, arc: {radius_m: 1, angle_deg: 90}}\n",
               "exactly one of line, arc, sine, waypoints");
  expect_error("paths:\n  a:\n    speed_mps: 1\n    segments:\n      - arc: {radius_m: -1, angle_deg: 90}\n",
               "paths.a.segments[0].arc.radius_m: expected a number in [0.1, 1000]");
  expect_error("paths:\n  a:\n    speed_mps: 1\n    heading: sideways\n    segments:\n      - line: {length_m: 1}\n",
               "paths.yaml:4: paths.a.heading");
  expect_error("paths:\n  a_name_that_is_far_too_long_for_the_message_field:\n    speed_mps: 1\n    segments:\n      - line: {length_m: 1}\n",
               "1 to 31 characters");
  expect_error("paths:\n  a:\n    speed_mps: 1\n    segments:\n      - waypoints: {points_m: [[1, 0], [0, 0]]}\n",
               "reverses the path");
  expect_error("paths:\n  a:\n    speed_mps: 1\n    segments:\n      - line: {length_m: 1, width_m: 2}\n",
               "paths.a.segments[0].line.width_m: unknown key");
}

TEST(Path, FileReadsEverySegmentKind) {
  const auto paths = load_paths(parse(R"(
paths:
  snake:
    speed_mps: 1.0
    heading: held
    heading_offset_deg: 90
    anchor: odometry
    segments:
      - sine: {amplitude_m: 2, wavelength_m: 12, length_m: 12}
      - line: {length_m: 1}
      - arc: {radius_m: 3, angle_deg: -90}
      - waypoints: {points_m: [[20, 0], [20, 5]], corner_radius_m: 0.5}
)"));
  const auto& p = paths.at("snake");
  EXPECT_EQ(p.heading, HeadingMode::Held);
  EXPECT_EQ(p.anchor, Anchor::OdometryFrame);
  EXPECT_NEAR(p.heading_offset_rad, kPi / 2, 1e-12);
  EXPECT_NEAR(p.samples.back().x_m, 20.0, 1e-9);
  EXPECT_NEAR(p.samples.back().y_m, 5.0, 1e-9);
}

TEST(Path, StartTangentAlignmentTurnsThePathOntoTheStartHeading) {
  const auto paths = load_paths(parse(R"(
paths:
  as_written:
    speed_mps: 1.0
    segments:
      - sine: {amplitude_m: 2, wavelength_m: 12, length_m: 12}
  lined_up:
    speed_mps: 1.0
    align: start_tangent
    segments:
      - sine: {amplitude_m: 2, wavelength_m: 12, length_m: 12}
)"));
  const kinematics::Pose2d start{3.0, -1.0, 0.4};
  const auto& a = paths.at("as_written");
  const auto& b = paths.at("lined_up");
  EXPECT_EQ(a.align, Alignment::Axis);
  EXPECT_EQ(b.align, Alignment::StartTangent);
  // The sine's first tangent is atan(2 pi 2 / 12) = 46 deg left of its axis.
  const double first = std::atan(kPi / 3);
  EXPECT_NEAR(a.origin(start).yaw_rad, 0.4, 1e-12);
  EXPECT_NEAR(b.origin(start).yaw_rad, 0.4 - first, 1e-9);
  const PathTrack placed(b.samples, b.origin(start));
  EXPECT_NEAR(placed.samples().front().x_m, 3.0, 1e-12);
  EXPECT_NEAR(placed.samples().front().y_m, -1.0, 1e-12);
  EXPECT_NEAR(placed.samples().front().heading_rad, 0.4, 1e-9) << "starts along the vehicle's heading";
}

TEST(Path, TheShippedSnakeStartsLinedUpWithTheVehicle) {
  const auto paths = load_paths(config::Node::load_file(testing::source_path("deploy/scenarios/paths.yaml")));
  for (const char* name : {"snake_3_5", "snake_3_5_crab"}) {
    const auto& p = paths.at(name);
    const PathTrack t(p.samples, p.origin({}));
    EXPECT_NEAR(t.samples().front().heading_rad, 0.0, 1e-9) << name;
  }
}

// ---- following, closed loop with an ideal vehicle --------------------------

struct Follow {
  double max_lateral = 0, max_heading = 0, max_speed = 0, final_s = 0;
  kinematics::Pose2d pose{};
  bool complete = false;
  double time_s = 0;
};

Follow follow(const PathSpec& spec, kinematics::Pose2d start, double max_wz = 0.8, double t_max = 200) {
  FollowerConfig cfg;
  cfg.max_lateral_accel_mps2 = 1.0;
  PathFollower f(spec, start, cfg, axis(2.0, 0.5, 1.0, 2.0), max_wz);
  Follow r;
  r.pose = start;
  TwistShaper guard(axis(2.0, 0.5, 1.0, 2.0), axis(2.0, 0.5, 1.0, 2.0), axis(max_wz, 1.0, 1.0, 4.0));
  for (double t = 0; t < t_max; t += kDt) {
    const auto out = f.step(r.pose, kDt);
    guard.step(out.twist, out.accel, kDt);
    r.pose = kinematics::integrate_pose(r.pose, guard.velocity(), kDt);
    if (out.s_m > 1.0) {  // after the heading has settled onto the path
      r.max_lateral = std::max(r.max_lateral, std::abs(out.lateral_error_m));
      r.max_heading = std::max(r.max_heading, std::abs(out.heading_error_rad));
    }
    r.max_speed = std::max(r.max_speed, out.speed_mps);
    r.final_s = out.s_m;
    r.time_s = t;
    if (out.complete && guard.at_rest()) {
      r.complete = true;
      break;
    }
  }
  return r;
}

PathSpec spec(const char* name, double speed, HeadingMode heading, PathBuilder b) {
  PathSpec p;
  p.name = name;
  p.speed_mps = speed;
  p.heading = heading;
  p.samples = b.finish();
  return p;
}

TEST(PathFollower, TracksThePapersSnakeWithTheHeadingOnTheTangent) {
  PathBuilder b;
  b.sine(2.0, 12.0, 12.0);
  b.sine(2.0, 20.0, 20.0);
  auto p = spec("snake", 1.0, HeadingMode::Tangent, b);
  p.anchor = Anchor::OdometryFrame;
  // Start aligned with the path's first tangent: atan(2 pi 2 / 12).
  const auto r = follow(p, {0, 0, std::atan(kPi / 3)});
  ASSERT_TRUE(r.complete) << "stopped at s = " << r.final_s << " of " << p.length_m();
  // The paper's two periods meet at a kink of atan(pi/3) - atan(pi/5) =
  // 0.244 rad: the heading cannot follow it at once, nor the velocity turn
  // without the acceleration limit.
  EXPECT_LT(r.max_lateral, 0.08);
  EXPECT_LT(r.max_heading, 0.25);
  EXPECT_NEAR(r.max_speed, 1.0, 1e-9);
  EXPECT_NEAR(r.pose.x_m, 32.0, 0.1);
  EXPECT_NEAR(r.pose.y_m, 0.0, 0.1);
}

TEST(PathFollower, HeldHeadingCrabsAlongTheSnake) {
  PathBuilder b;
  b.sine(2.0, 12.0, 12.0);
  const auto p = spec("snake_crab", 1.0, HeadingMode::Held, b);
  const auto r = follow(p, {5.0, -1.0, 0.3});
  ASSERT_TRUE(r.complete);
  EXPECT_LT(r.max_lateral, 0.05);
  EXPECT_NEAR(r.pose.yaw_rad, 0.3, 1e-3) << "the yaw must not follow the path";
  // The path is placed at the start pose.
  EXPECT_NEAR(r.pose.x_m, 5.0 + 12.0 * std::cos(0.3), 0.1);
  EXPECT_NEAR(r.pose.y_m, -1.0 + 12.0 * std::sin(0.3), 0.1);
}

TEST(PathFollower, DrivesACircleTwiceAndStopsAtTheEnd) {
  PathBuilder b;
  b.arc(3.0, 4 * kPi);
  const auto p = spec("circle", 1.0, HeadingMode::Tangent, b);
  const auto r = follow(p, {});
  ASSERT_TRUE(r.complete);
  EXPECT_NEAR(r.final_s, 12 * kPi, 0.1);
  EXPECT_LT(r.max_lateral, 0.05);
  EXPECT_NEAR(r.pose.x_m, 0.0, 0.1);
  EXPECT_NEAR(r.pose.y_m, 0.0, 0.1);
}

TEST(PathFollower, SlowsForCurvesItCannotTakeAtSpeed) {
  PathBuilder b;
  b.line(10.0);
  b.arc(1.0, kPi);
  b.line(10.0);
  const auto p = spec("hairpin", 2.0, HeadingMode::Tangent, b);
  FollowerConfig cfg;
  cfg.max_lateral_accel_mps2 = 0.5;
  PathFollower f(p, {}, cfg, axis(2.0, 0.5, 1.0, 2.0), 0.8);
  // In the hairpin: min(sqrt(0.5 / 1), 0.8 * 0.8 / 1) = 0.64 m/s.
  EXPECT_NEAR(f.profile()[f.profile().size() / 2], 0.64, 1e-9);
  const auto r = follow(p, {});
  ASSERT_TRUE(r.complete);
  EXPECT_LT(r.max_lateral, 0.1);
}

TEST(PathFollower, CorrectsAnInitialOffset) {
  PathBuilder b;
  b.line(20.0);
  const auto p = spec("line", 0.5, HeadingMode::Held, b);
  FollowerConfig cfg;
  PathFollower f(p, {}, cfg, axis(2.0, 0.5, 1.0, 2.0), 0.8);
  kinematics::Pose2d pose{0.0, 0.4, 0.0};  // 0.4 m left of the line
  FollowerOutput out;
  for (int i = 0; i < 1500; ++i) {
    out = f.step(pose, kDt);
    pose = kinematics::integrate_pose(pose, out.twist, kDt);
  }
  EXPECT_NEAR(pose.y_m, 0.0, 0.01);
  EXPECT_GT(pose.x_m, 10.0);
}

// ---- the planner -------------------------------------------------------------

PlannerConfig planner_config() {
  PlannerConfig c;
  c.vx = axis(2.0, 0.5, 1.0, 2.0);
  c.vy = axis(1.5, 0.5, 0.8, 2.0);
  c.wz = axis(0.8, 0.5, 1.0, 2.0);
  c.normal = {0.5, 0.5, 0.3};
  c.turbo = {1.5, 1.0, 0.6};
  c.path.max_lateral_accel_mps2 = 1.0;
  return c;
}

msg::OperatorInput velocity(double vx, double vy, double wz, msg::DriveMode mode = msg::DriveMode::Omni) {
  msg::OperatorInput in{};
  in.input = msg::InputSource::Scenario;
  in.deadman = true;
  in.mode = mode;
  in.direct_velocity = true;
  in.vx_mps = vx;
  in.vy_mps = vy;
  in.wz_radps = wz;
  return in;
}

// The planner driving an ideal vehicle whose odometry is its true pose.
struct Bench {
  Planner planner;
  std::int64_t now = 1'000'000'000;
  kinematics::Pose2d pose{};
  kinematics::BodyTwist disturbance{};  // added to the vehicle's motion, seen by odometry
  bool odometry = true;
  msg::BodySetpoint sp{};

  explicit Bench(PlannerConfig c = planner_config(), std::map<std::string, PathSpec> paths = {})
      : planner(std::move(c), std::move(paths)) {}

  void tick(const msg::OperatorInput* in, bool estop = false) {
    now += kDtNs;
    if (in != nullptr) {
      auto stamped = *in;  // as a Writer would: the sender's clock
      stamped.header.stamp_ns = now;
      planner.on_input(stamped, now);
    }
    sp = planner.step(now, kDt, estop);
    pose = kinematics::integrate_pose(pose, {sp.vx_mps + disturbance.vx_mps, sp.vy_mps + disturbance.vy_mps,
                                             sp.wz_radps + disturbance.wz_radps}, kDt);
    if (odometry) {
      msg::Odometry o{};
      o.x_m = pose.x_m;
      o.y_m = pose.y_m;
      o.yaw_rad = pose.yaw_rad;
      planner.on_odometry(o, now);
    }
  }
  void run(const msg::OperatorInput& in, double seconds) {
    for (int i = 0; i < static_cast<int>(seconds / kDt + 0.5); ++i) tick(&in);
  }
  bool has_notice(std::string_view key) {
    for (const auto& n : planner.take_notices()) {
      if (n.key == key) return true;
    }
    return false;
  }
};

TEST(Planner, SilentInputStopsAtTheDecelerationLimitAfterTheTimeout) {
  Bench b;
  b.run(velocity(1.2, 0, 0), 5.0);
  ASSERT_DOUBLE_EQ(b.sp.vx_mps, 1.2);
  b.planner.take_notices();
  // Input goes silent: the command holds for the timeout (250 ms), then
  // ramps down at 1.0 m/s^2 — it never keeps the last command.
  int held = 0, ramp = 0;
  double prev = b.sp.vx_mps;
  while (b.sp.vx_mps > 0 && held + ramp < 1000) {
    b.tick(nullptr);
    if (b.sp.vx_mps == prev) {
      ++held;
    } else {
      ++ramp;
      if (b.sp.vx_mps > 0) {
        EXPECT_NEAR(prev - b.sp.vx_mps, 1.0 * kDt, 1e-9);
        EXPECT_TRUE(b.sp.enable) << "the drives must follow the ramp down";
      }
    }
    prev = b.sp.vx_mps;
  }
  EXPECT_EQ(held, 12);  // 12 cycles of 20 ms are within 250 ms; the 13th is not
  EXPECT_NEAR(ramp * kDt, 1.2 / 1.0, kDt + 1e-9);
  EXPECT_EQ(b.planner.stop_reason(), StopReason::NoInput);
  EXPECT_TRUE(b.has_notice("operator_input.timeout"));
  EXPECT_FALSE(b.sp.enable) << "at rest: the drives may disable";
  b.tick(nullptr);
  EXPECT_FALSE(b.sp.enable);
  EXPECT_EQ(b.sp.vx_mps, 0.0);
}

TEST(Planner, ReleasingTheDeadmanStopsAtOnce) {
  Bench b;
  b.run(velocity(0, 0.8, 0), 5.0);
  ASSERT_DOUBLE_EQ(b.sp.vy_mps, 0.8);
  auto in = velocity(0, 0.8, 0);
  in.deadman = false;
  b.tick(&in);
  EXPECT_NEAR(b.sp.vy_mps, 0.8 - 0.8 * kDt, 1e-9) << "vy's deceleration limit is 0.8 m/s^2";
  b.run(in, 1.0 + kDt);
  EXPECT_EQ(b.sp.vy_mps, 0.0);
  EXPECT_EQ(b.planner.stop_reason(), StopReason::Deadman);
  // Pressed again, it moves again.
  b.run(velocity(0, 0.8, 0), 5.0);
  EXPECT_DOUBLE_EQ(b.sp.vy_mps, 0.8);
}

TEST(Planner, DeadmanNotRequiredWhenConfiguredSo) {
  auto c = planner_config();
  c.require_deadman = false;
  Bench b(c);
  auto in = velocity(0.5, 0, 0);
  in.deadman = false;
  b.run(in, 3.0);
  EXPECT_DOUBLE_EQ(b.sp.vx_mps, 0.5);
}

TEST(Planner, RefusesBadInputAndKeepsTheLastValidOneUntilTheTimeout) {
  Bench b;
  b.run(velocity(1.0, 0, 0), 4.0);
  auto bad = velocity(std::numeric_limits<double>::quiet_NaN(), 0, 0);
  EXPECT_FALSE(b.planner.on_input(bad, b.now));
  EXPECT_TRUE(b.has_notice("operator_input.not_finite"));
  auto fast = velocity(9.0, 0, 0);
  EXPECT_FALSE(b.planner.on_input(fast, b.now));
  EXPECT_TRUE(b.has_notice("operator_input.velocity_range"));
  auto stick = velocity(0, 0, 0);
  stick.direct_velocity = false;
  stick.stick_x = 1.5;
  EXPECT_FALSE(b.planner.on_input(stick, b.now));
  EXPECT_TRUE(b.has_notice("operator_input.stick_range"));
  // Only bad input arrives now: the last valid command holds, then the timeout stops it.
  for (int i = 0; i < 12; ++i) b.tick(&bad);
  EXPECT_DOUBLE_EQ(b.sp.vx_mps, 1.0);
  for (int i = 0; i < 100; ++i) b.tick(&bad);
  EXPECT_EQ(b.sp.vx_mps, 0.0);
  EXPECT_EQ(b.planner.stop_reason(), StopReason::NoInput);
}

TEST(Planner, EStopButtonEngagesResetReleasesAndMotionNeedsNeutralFirst) {
  Bench b;
  b.run(velocity(1.0, 0, 0), 4.0);
  auto press = velocity(1.0, 0, 0);
  press.estop = true;
  b.tick(&press);
  EXPECT_EQ(b.planner.take_estop_request(), EStopRequest::Engage);
  EXPECT_NE(b.planner.estop_reason().find("e-stop button"), std::string::npos);
  EXPECT_FALSE(b.sp.enable);
  EXPECT_EQ(b.sp.vx_mps, 0.0) << "the e-stop zeroes at once";
  b.run(velocity(1.0, 0, 0), 1.0);  // button released: still engaged (latched)
  EXPECT_EQ(b.sp.vx_mps, 0.0);
  auto reset = velocity(1.0, 0, 0);
  reset.reset = true;
  b.tick(&reset);
  EXPECT_EQ(b.planner.take_estop_request(), EStopRequest::Release);
  // Released, but the operator still asks for 1 m/s: no jump-start.
  b.run(velocity(1.0, 0, 0), 1.0);
  EXPECT_EQ(b.sp.vx_mps, 0.0);
  EXPECT_EQ(b.planner.stop_reason(), StopReason::Rearm);
  auto neutral = velocity(0, 0, 0);
  neutral.deadman = false;
  b.tick(&neutral);
  b.run(velocity(1.0, 0, 0), 4.0);
  EXPECT_DOUBLE_EQ(b.sp.vx_mps, 1.0);
}

TEST(Planner, AnEStopFromAnotherProcessAlsoStops) {
  Bench b;
  b.run(velocity(1.0, 0, 0), 4.0);
  auto in = velocity(1.0, 0, 0);
  b.tick(&in, /*estop=*/true);
  EXPECT_EQ(b.sp.vx_mps, 0.0);
  EXPECT_FALSE(b.sp.enable);
  EXPECT_EQ(b.planner.take_estop_request(), EStopRequest::None) << "not ours to release";
}

// Issue 11, finding 5: an operator frozen past the timeout (teleop under
// SIGSTOP, a radio out of range) that comes back still asking for motion does
// not resume it: the planner holds zero until it has seen the operator at
// neutral.
TEST(Planner, AStaleOperatorThatComesBackDoesNotResumeUntilSeenAtNeutral) {
  Bench b;
  b.run(velocity(0.8, 0, 0), 5.0);
  ASSERT_DOUBLE_EQ(b.sp.vx_mps, 0.8);
  for (int i = 0; i < 100; ++i) b.tick(nullptr);  // frozen for 2 s
  ASSERT_EQ(b.sp.vx_mps, 0.0);
  b.planner.take_notices();
  // Thawed, its stream says 0.8 m/s again, as when it froze.
  b.run(velocity(0.8, 0, 0), 5.0);
  EXPECT_EQ(b.sp.vx_mps, 0.0) << "resumed motion after a timeout without the operator letting go";
  EXPECT_EQ(b.planner.stop_reason(), StopReason::Returned);
  EXPECT_TRUE(b.has_notice("operator_input.returned"));
  auto neutral = velocity(0, 0, 0);
  neutral.deadman = false;
  b.tick(&neutral);
  b.run(velocity(0.8, 0, 0), 4.0);
  EXPECT_DOUBLE_EQ(b.sp.vx_mps, 0.8) << "after neutral the operator drives again";
}

TEST(Planner, WhereConfiguredAReturningOperatorMustAlsoReset) {
  auto c = planner_config();
  c.reset_after_timeout = true;
  Bench b(c);
  b.run(velocity(0.8, 0, 0), 5.0);
  for (int i = 0; i < 50; ++i) b.tick(nullptr);
  auto neutral = velocity(0, 0, 0);
  neutral.deadman = false;
  b.run(neutral, 0.5);
  b.run(velocity(0.8, 0, 0), 2.0);
  EXPECT_EQ(b.sp.vx_mps, 0.0) << "neutral alone is not enough";
  auto reset = neutral;
  reset.reset = true;
  b.tick(&reset);
  b.run(neutral, 0.2);
  b.run(velocity(0.8, 0, 0), 4.0);
  EXPECT_DOUBLE_EQ(b.sp.vx_mps, 0.8);
}

// Issue 11, finding 4: only the deployment's operators drive and reset; a
// stranger's e-stop press still stops.
TEST(Planner, OnlyOperatorsDriveAndResetAnyoneMayStop) {
  Bench b;
  auto stranger = velocity(0.8, 0, 0);
  EXPECT_FALSE(b.planner.on_input(stranger, b.now, /*from_operator=*/false, "'rogue@x' is not an operator (teleop)"));
  EXPECT_TRUE(b.has_notice("operator_input.not_operator"));
  b.run(velocity(0.5, 0, 0), 4.0);
  ASSERT_DOUBLE_EQ(b.sp.vx_mps, 0.5);
  // The operator presses the e-stop.
  auto press = velocity(0.5, 0, 0);
  press.estop = true;
  b.tick(&press);
  ASSERT_EQ(b.planner.take_estop_request(), EStopRequest::Engage);
  b.run(velocity(0.5, 0, 0), 0.5);
  // A stranger's reset edge, then its drive command: refused.
  auto foreign = velocity(0, 0, 0);
  foreign.header.source = "rogue@laptop";
  foreign.deadman = false;
  foreign.reset = true;
  b.now += 1'000'000;
  EXPECT_FALSE(b.planner.on_input(foreign, b.now, false, "'rogue@laptop' is not an operator (teleop)"));
  EXPECT_TRUE(b.has_notice("reset.refused"));
  EXPECT_EQ(b.planner.take_estop_request(), EStopRequest::None);
  b.run(velocity(0.5, 0, 0), 2.0);
  EXPECT_EQ(b.sp.vx_mps, 0.0) << "the operator's e-stop holds";
  // A stranger's e-stop press does stop a moving vehicle.
  Bench c;
  c.run(velocity(0.5, 0, 0), 4.0);
  auto stop = velocity(0, 0, 0);
  stop.header.source = "rogue@laptop";
  stop.estop = true;
  c.planner.on_input(stop, c.now, false, "not an operator");
  EXPECT_EQ(c.planner.take_estop_request(), EStopRequest::Engage);
}

TEST(Planner, FollowsThePapersSinusoidalYawRateClosely) {
  // §3.2 through the planner's limits: wz = 25 sin(2 pi t / 10 s) deg/s with
  // vx = vy = 0.5 m/s. The scenario's slope is fed forward: the setpoint is
  // the command, not a lagging copy of it.
  Bench b;
  double worst = 0;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * kDt;
    const double wz = 25.0 * kPi / 180 * std::sin(2 * kPi * t / 10.0);
    const auto in = velocity(0.5, 0.5, wz);
    b.tick(&in);
    if (t > 5.0) worst = std::max(worst, std::abs(b.sp.wz_radps - wz));
  }
  std::printf("3.2 yaw rate through the planner: largest |setpoint - command| %.4f rad/s (%.2f deg/s)\n", worst,
              worst * 180 / kPi);
  EXPECT_LT(worst * 180 / kPi, 0.05);
  EXPECT_DOUBLE_EQ(b.sp.vx_mps, 0.5);
}

TEST(Planner, SticksScaleWithTurbo) {
  Bench b;
  auto in = velocity(0, 0, 0);
  in.direct_velocity = false;
  in.stick_x = 1.0;
  in.stick_y = -0.5;
  in.stick_yaw = 0.5;
  b.run(in, 6.0);
  EXPECT_DOUBLE_EQ(b.sp.vx_mps, 0.5);
  EXPECT_DOUBLE_EQ(b.sp.vy_mps, -0.25);
  EXPECT_DOUBLE_EQ(b.sp.wz_radps, 0.15);
  in.turbo = true;
  b.run(in, 6.0);
  EXPECT_DOUBLE_EQ(b.sp.vx_mps, 1.5);
}

TEST(Planner, StraightHoldsTheHeadingAndTheLineAgainstADisturbance) {
  Bench b;
  b.disturbance = {0.0, 0.03, 0.02};  // the vehicle drifts left and turns left
  auto in = velocity(1.0, 0.4, 0.3, msg::DriveMode::Straight);  // vy and wz are not straight: ignored
  b.run(in, 20.0);
  EXPECT_NEAR(b.pose.yaw_rad, 0.0, 0.02);
  EXPECT_NEAR(b.pose.y_m, 0.0, 0.1);
  EXPECT_GT(b.pose.x_m, 15.0);
  EXPECT_NEAR(b.sp.vx_mps, 1.0, 0.01);
}

TEST(Planner, StraightWithoutOdometryRunsOpenLoopAndSaysSo) {
  Bench b;
  b.odometry = false;
  b.run(velocity(1.0, 0, 0, msg::DriveMode::Straight), 4.0);
  EXPECT_DOUBLE_EQ(b.sp.vx_mps, 1.0);
  EXPECT_EQ(b.sp.wz_radps, 0.0);
  EXPECT_TRUE(b.has_notice("odometry.stale.heading"));
}

TEST(Planner, ObliqueKeepsItsDirectionWhileAccelerating) {
  Bench b;
  auto in = velocity(0, 0, 0, msg::DriveMode::Oblique);
  in.direct_velocity = false;
  in.stick_x = 1.0;  // the stick's component along the 30 degree direction
  in.oblique_angle_rad = kPi / 6;
  for (int i = 0; i < 300; ++i) {
    b.tick(&in);
    if (std::hypot(b.sp.vx_mps, b.sp.vy_mps) > 1e-6) {
      EXPECT_NEAR(std::atan2(b.sp.vy_mps, b.sp.vx_mps), kPi / 6, 1e-3) << "at cycle " << i;
    }
  }
  EXPECT_NEAR(std::hypot(b.sp.vx_mps, b.sp.vy_mps), 0.5 * std::cos(kPi / 6), 1e-6);
  EXPECT_NEAR(std::atan2(b.pose.y_m, b.pose.x_m), kPi / 6, 1e-3);
}

TEST(Planner, RotateTurnsInPlace) {
  Bench b;
  b.run(velocity(1.0, 1.0, 0.4, msg::DriveMode::Rotate), 5.0);
  EXPECT_EQ(b.sp.vx_mps, 0.0);
  EXPECT_EQ(b.sp.vy_mps, 0.0);
  EXPECT_DOUBLE_EQ(b.sp.wz_radps, 0.4);
  EXPECT_EQ(b.pose.x_m, 0.0);
}

TEST(Planner, IdleStopsComfortablyAndDisablesAtRest) {
  Bench b;
  b.run(velocity(1.0, 0, 0), 4.0);
  b.run(velocity(1.0, 0, 0, msg::DriveMode::Idle), 5.0);
  EXPECT_EQ(b.sp.vx_mps, 0.0);
  EXPECT_FALSE(b.sp.enable);
  EXPECT_EQ(b.planner.stop_reason(), StopReason::Idle);
}

std::map<std::string, PathSpec> library() {
  PathBuilder line;
  line.line(6.0);
  PathBuilder circle;
  circle.arc(3.0, 2 * kPi);
  std::map<std::string, PathSpec> m;
  m.emplace("line", spec("line", 1.0, HeadingMode::Held, line));
  m.emplace("circle", spec("circle", 1.0, HeadingMode::Tangent, circle));
  return m;
}

msg::OperatorInput path(const char* name) {
  auto in = velocity(0, 0, 0, msg::DriveMode::Path);
  in.direct_velocity = false;
  in.path_name = name;
  return in;
}

TEST(Planner, FollowsANamedPathFromWhereItStarts) {
  Bench b(planner_config(), library());
  b.pose = {2.0, 1.0, kPi / 2};
  b.run(velocity(0, 0, 0), 0.1);  // odometry at the start pose
  b.run(path("circle"), 40.0);
  ASSERT_NE(b.planner.follower(), nullptr);
  EXPECT_TRUE(b.planner.follower()->complete());
  EXPECT_NEAR(b.pose.x_m, 2.0, 0.1);
  EXPECT_NEAR(b.pose.y_m, 1.0, 0.1);
  EXPECT_FALSE(b.sp.enable);
  bool started = false, complete = false;
  for (const auto& n : b.planner.take_notices()) {
    started |= n.key == "path.started";
    complete |= n.key == "path.complete";
  }
  EXPECT_TRUE(started);
  EXPECT_TRUE(complete);
}

TEST(Planner, PathResumesWhereItWasAfterTheDeadman) {
  Bench b(planner_config(), library());
  b.run(path("line"), 3.0);
  const double x = b.pose.x_m;
  ASSERT_GT(x, 0.5);
  auto released = path("line");
  released.deadman = false;
  b.run(released, 2.0);
  EXPECT_EQ(b.sp.vx_mps, 0.0);
  b.run(path("line"), 20.0);
  EXPECT_NEAR(b.pose.x_m, 6.0, 0.06) << "the path continued instead of restarting";
}

TEST(Planner, PathNeedsOdometry) {
  Bench b(planner_config(), library());
  b.odometry = false;
  b.run(path("line"), 1.0);
  EXPECT_EQ(b.planner.stop_reason(), StopReason::NoOdometry);
  EXPECT_TRUE(b.has_notice("odometry.stale"));
  EXPECT_EQ(b.sp.vx_mps, 0.0);
}

TEST(Planner, UnknownPathIsRefusedWithTheKnownNames) {
  Bench b(planner_config(), library());
  b.run(path("snake"), 0.5);
  EXPECT_EQ(b.planner.stop_reason(), StopReason::PathError);
  bool found = false;
  for (const auto& n : b.planner.take_notices()) {
    if (n.key == "path.unknown") {
      found = true;
      EXPECT_NE(n.message.find("circle, line"), std::string::npos) << n.message;
    }
  }
  EXPECT_TRUE(found);
}

TEST(PlannerConfig, ReadsTheShippedFileAndRefusesSticksBeyondTheLimits) {
  const auto c = read_config(config::Node::parse(R"(
limits:
  vx: {speed_mps: 2.0, accel_mps2: 0.5, decel_mps2: 1.0, jerk_mps3: 2.0}
  vy: {speed_mps: 1.5, accel_mps2: 0.5, decel_mps2: 1.0, jerk_mps3: 2.0}
  wz: {speed_radps: 0.8, accel_radps2: 0.5, decel_radps2: 1.0, jerk_radps3: 2.0}
sticks:
  normal: {vx_mps: 0.5, vy_mps: 0.5, wz_radps: 0.3}
  turbo: {vx_mps: 1.5, vy_mps: 1.0, wz_radps: 0.6}
input: {timeout_ms: 300}
)", "planner.yaml"));
  EXPECT_EQ(c.input_timeout_ns, 300'000'000);
  EXPECT_DOUBLE_EQ(c.wz.jerk, 2.0);
  try {
    read_config(config::Node::parse(R"(
limits:
  vx: {speed_mps: 2.0, accel_mps2: 0.5, decel_mps2: 1.0, jerk_mps3: 2.0}
  vy: {speed_mps: 1.5, accel_mps2: 0.5, decel_mps2: 1.0, jerk_mps3: 2.0}
  wz: {speed_radps: 0.8, accel_radps2: 0.5, decel_radps2: 1.0, jerk_radps3: 2.0}
sticks:
  normal: {vx_mps: 0.5, vy_mps: 0.5, wz_radps: 0.3}
  turbo: {vx_mps: 2.5, vy_mps: 1.0, wz_radps: 0.6}
)", "planner.yaml"));
    ADD_FAILURE() << "accepted a stick scale beyond the limit";
  } catch (const config::Error& e) {
    EXPECT_NE(std::string(e.what()).find("planner.yaml:8: sticks.turbo.vx_mps: 2.500 exceeds limits.vx.speed_mps"),
              std::string::npos)
        << e.what();
  }
}

TEST(PlannerConfig, TheShippedFilesLoadAndEveryScenarioPathExists) {
  const auto cfg = config::Node::load_file(testing::source_path("deploy/config/planner.yaml"));
  const auto c = read_config(cfg);
  EXPECT_EQ(c.input_timeout_ns, 250'000'000);
  EXPECT_TRUE(c.require_deadman);
  ASSERT_EQ(cfg.at("path").get<std::string>("file"), "../scenarios/paths.yaml");
  EXPECT_EQ(cfg.get<std::string>("vehicle"), "../vehicles/table1.yaml");  // read by main.cpp: the door rule's ranges
  cfg.check_all_used();
  const auto doc = config::Node::load_file(testing::source_path("deploy/scenarios/paths.yaml"));
  const auto paths = load_paths(doc);
  doc.check_all_used();
  for (const auto& e : std::filesystem::directory_iterator(testing::source_path("deploy/scenarios"))) {
    if (e.path().extension() != ".yaml" || e.path().filename() == "paths.yaml") continue;
    const auto sc = config::Node::load_file(e.path());
    for (const auto& step : sc.at("steps").items()) {
      if (auto name = step.find<std::string>("path")) {
        EXPECT_TRUE(paths.count(*name)) << step.where() << ": path '" << *name << "' is not in paths.yaml";
      }
    }
  }
  // §3.5's two periods: 12 m and 20 m along the axis.
  EXPECT_NEAR(paths.at("snake_3_5").samples.back().x_m, 32.0, 1e-9);
  EXPECT_NEAR(paths.at("circle_r3").length_m(), 12 * kPi, 1e-2);
}

}  // namespace
}  // namespace chassis::planner
