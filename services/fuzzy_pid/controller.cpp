#include "controller.hpp"

#include <algorithm>
#include <cmath>

#include "chassis/control/msg.hpp"

namespace chassis::fuzzy_pid {
namespace {

std::array<control::FuzzyPid, 4> make_wheels(const ControllerConfig& c) {
  return {control::FuzzyPid(c.wheel[0]), control::FuzzyPid(c.wheel[1]), control::FuzzyPid(c.wheel[2]),
          control::FuzzyPid(c.wheel[3])};
}
std::array<control::FuzzyPid, 3> make_body(const ControllerConfig& c) {
  return {control::FuzzyPid(c.body[0]), control::FuzzyPid(c.body[1]), control::FuzzyPid(c.body[2])};
}

}  // namespace

Controller::Controller(const ControllerConfig& config, const kinematics::Kinematics& kinematics)
    : config_(config),
      kinematics_(kinematics),
      wheel_(make_wheels(config)),
      body_(make_body(config)),
      yaw_rate_(config.yaw_rate) {
  if (config_.tuning) {
    for (auto& w : wheel_) w.set_mode(*config_.tuning);
    for (auto& b : body_) b.set_mode(*config_.tuning);
  }
}

void Controller::fill_commands(const std::array<double, 4>& cmd, bool enable, Outputs& out) const noexcept {
  auto& c = out.commands;
  c.enable = enable;
  c.quick_stop = false;
  c.mode = config_.command_mode;
  for (std::size_t i = 0; i < 4; ++i) {
    c.speed_radps[i] = cmd[i];
    c.throttle_pct[i] = std::clamp(100.0 * cmd[i] / config_.throttle_full_scale_radps, -100.0, 100.0);
  }
}

void Controller::hold_zero(Outputs& out, bool quick_stop, bool enable) noexcept {
  // The PIDs restart from zero output: no windup carried into the restart.
  for (auto& w : wheel_) w.reset(0.0);
  for (auto& b : body_) b.reset(0.0);
  reference_ = {};
  last_command_ = {};
  have_filtered_ = false;
  fill_commands({}, enable, out);
  out.commands.quick_stop = quick_stop;
}

void Controller::cycle(const Inputs& in, std::int64_t now_ns, Outputs& out) noexcept {
  const double dt_cycle =
      last_cycle_ns_ == 0 ? config_.period_s : static_cast<double>(now_ns - last_cycle_ns_) * 1e-9;
  last_cycle_ns_ = now_ns;
  out.conditions = 0;
  out.updated = false;
  out.state.fuzzy = config_.tuning ? *config_.tuning == control::TuningMode::Fuzzy
                                   : config_.wheel[0].mode == control::TuningMode::Fuzzy;
  out.state.outer_loop = config_.outer_loop;
  out.state.yaw_rate_from_imu = false;

  const bool targets_fresh =
      in.targets.received_ns != 0 && now_ns - in.targets.received_ns <= config_.targets_timeout_ns;
  const bool state_fresh = in.state.received_ns != 0 && now_ns - in.state.received_ns <= config_.state_timeout_ns;
  if (!targets_fresh) out.conditions |= kTargetsStale;
  if (!state_fresh) out.conditions |= kStateStale;

  // The gyro is judged, and its bias learnt, on every cycle — at rest above
  // all, where the vehicle is disabled or idle and the loops below do not
  // run: there the true yaw rate is 0 and the reading is the bias.
  if (config_.outer_loop && config_.yaw_rate.source == YawRateSource::Imu) {
    const double still = config_.yaw_rate.standstill_speed_radps;
    bool at_rest = state_fresh;
    for (std::size_t i = 0; i < 4; ++i) {
      at_rest = at_rest && std::abs(in.state.msg.speed_radps[i]) < still &&
                (!targets_fresh || !in.targets.msg.enable || std::abs(in.targets.msg.speed_radps[i]) < still);
    }
    const double encoder_wz =
        kinematics_.body_twist(kinematics::WheelSpeeds::from_array(in.state.msg.speed_radps)).wz_radps;
    yaw_ = yaw_rate_.update(in.imu.msg, in.imu.received_ns, encoder_wz, at_rest, now_ns);
    if (!yaw_.from_imu) {
      if (yaw_.imu_silent) out.conditions |= kImuSilent;
      if (yaw_.bias_runaway) out.conditions |= kImuBias;
    }
  }

  if (in.estop) {
    out.conditions |= kEStop;
    hold_zero(out, /*quick_stop=*/true, /*enable=*/false);
    return;
  }
  if (!state_fresh) {
    hold_zero(out, false, /*enable=*/true);
    return;
  }

  // The reference: the targets while fresh; a ramp to zero at the stale
  // deceleration otherwise — a controlled stop, never "keep the last command".
  bool enable = true;
  if (targets_fresh) {
    enable = in.targets.msg.enable;
    if (!enable) out.conditions |= kDisabled;
    // The targets carry their rate (the planner's feed-forward through A):
    // between two of them the reference moves on at that rate, as the
    // planner's own setpoint does, instead of waiting for the next step.
    const double ahead =
        std::clamp(static_cast<double>(now_ns - in.targets.received_ns) * 1e-9, 0.0, config_.target_extrapolation_s);
    for (std::size_t i = 0; i < 4; ++i) {
      reference_[i] = enable ? in.targets.msg.speed_radps[i] + ahead * in.targets.msg.accel_radps2[i] : 0.0;
    }
  } else {
    const double step = config_.stale_decel_radps2 * dt_cycle;
    for (auto& r : reference_) r = r > 0 ? std::max(0.0, r - step) : std::min(0.0, r + step);
  }
  if (!enable) {
    hold_zero(out, false, false);
    out.conditions |= kDisabled;
    return;
  }

  const auto& ws = in.state.msg;
  const bool new_state = ws.header.seq != last_state_seq_ || ws.header.stamp_ns != last_state_stamp_;
  if (!new_state && last_update_ns_ != 0) {
    fill_commands(last_command_, true, out);  // hold until the encoders say more
    return;
  }
  last_state_seq_ = ws.header.seq;
  last_state_stamp_ = ws.header.stamp_ns;
  const double dt = last_update_ns_ == 0 ? dt_cycle : static_cast<double>(now_ns - last_update_ns_) * 1e-9;
  last_update_ns_ = now_ns;
  if (dt <= 0) {
    fill_commands(last_command_, true, out);
    return;
  }

  // Backward-Euler first-order filter: stable for any dt, exact pass-through
  // at 0. The reference goes through the same filter before it meets the
  // filtered measurement, so the filter's lag does not show as an error.
  const double alpha = config_.measurement_filter_s > 0 ? dt / (config_.measurement_filter_s + dt) : 1.0;
  for (std::size_t i = 0; i < 4; ++i) {
    filtered_[i] = have_filtered_ ? filtered_[i] + alpha * (ws.speed_radps[i] - filtered_[i]) : ws.speed_radps[i];
  }

  // What the measurement is compared with: the reference at the time the
  // measured speeds describe. An encoder speed is a count difference over
  // the encoders' last sample period, so it tells where the wheel was about
  // half a period before the WheelState was sent (measurement_delay), and
  // by the time this cycle runs the sample is older still, by up to one of
  // this loop's periods, depending on how the two loops happen to be phased.
  // Against the reference of now, the PIDs would take that age for a lag
  // and drive the wheels ahead of their targets by it: a lead of 0 to 10 ms
  // that changed from one start of the stack to the next. The contact lead
  // then moves the wheels' reference that much ahead on purpose.
  std::array<double, 4> reference = reference_;
  std::array<double, 4> compared = reference_;
  if (targets_fresh && config_.target_extrapolation_s > 0) {
    const double at_measurement = static_cast<double>(in.state.received_ns - in.targets.received_ns) * 1e-9 -
                                  config_.measurement_delay_s + config_.contact_lead_s;
    const double ahead = std::clamp(at_measurement, -config_.target_extrapolation_s, config_.target_extrapolation_s);
    for (std::size_t i = 0; i < 4; ++i) {
      compared[i] = in.targets.msg.speed_radps[i] + ahead * in.targets.msg.accel_radps2[i];
    }
  }

  // Outer loop: body velocity from the wheel speeds (the odometry's A+ w,
  // computed here rather than read back through the distributor, which would
  // add a hop of latency), corrected in the body space and mapped to the
  // wheels through A.
  if (config_.outer_loop && targets_fresh) {
    const auto& tg = in.targets.msg;
    // The body velocity the targets ask for, and its rate (A+ of the wheel
    // accelerations, so desaturated like them), at the instant the
    // measurement describes, as for the wheels above, and through the
    // measurement's filter, as the wheels' reference is.
    const auto rate = kinematics_.body_twist(kinematics::WheelSpeeds::from_array(tg.accel_radps2));
    const double ref_now[3] = {tg.body_vx_mps, tg.body_vy_mps, tg.body_wz_radps};
    const double ref_rate[3] = {rate.vx_mps, rate.vy_mps, rate.wz_radps};
    const double cap = config_.target_extrapolation_s;
    const double ahead =
        cap > 0 ? std::clamp(static_cast<double>(in.state.received_ns - in.targets.received_ns) * 1e-9 -
                                 config_.measurement_delay_s + config_.contact_lead_s,
                             -cap, cap)
                : 0.0;
    const auto measured = kinematics_.body_twist(kinematics::WheelSpeeds::from_array(filtered_));
    double meas[3] = {measured.vx_mps, measured.vy_mps, measured.wz_radps};
    if (config_.yaw_rate.source == YawRateSource::Imu) {
      // The gyro's yaw rate when it can be trusted (yaw_rate.hpp), through
      // the measurement's filter as the reference is; the odometry's
      // otherwise, in this same cycle. A change of source starts the filter
      // from the other's value, so the channel sees no step but the
      // difference between the two.
      const auto& yr = yaw_;
      if (yr.from_imu) {
        const double from = !have_filtered_ ? yr.wz_radps : yaw_from_imu_ ? filtered_yaw_rate_ : measured.wz_radps;
        filtered_yaw_rate_ = from + alpha * (yr.wz_radps - from);
        meas[2] = filtered_yaw_rate_;
      }
      yaw_from_imu_ = yr.from_imu;
      out.state.yaw_rate_from_imu = yr.from_imu;
    }
    double ref[3];
    for (std::size_t j = 0; j < 3; ++j) {
      const double r = ref_now[j] + ref_rate[j] * ahead;
      filtered_body_reference_[j] =
          have_filtered_ ? filtered_body_reference_[j] + alpha * (r - filtered_body_reference_[j]) : r;
      ref[j] = filtered_body_reference_[j];
    }
    kinematics::BodyTwist correction;
    double* c[3] = {&correction.vx_mps, &correction.vy_mps, &correction.wz_radps};
    for (std::size_t j = 0; j < 3; ++j) {
      if (!config_.body_channels[j]) continue;
      *c[j] = body_[j].step(ref[j], meas[j], dt);
      out.state.body[j] = control::to_msg(body_[j].state());
    }
    const auto dw = kinematics_.wheel_speeds(correction);
    for (std::size_t i = 0; i < 4; ++i) {
      reference[i] += dw.radps(static_cast<int>(i));
      compared[i] += dw.radps(static_cast<int>(i));
    }
  }

  for (std::size_t i = 0; i < 4; ++i) {
    filtered_reference_[i] =
        have_filtered_ ? filtered_reference_[i] + alpha * (compared[i] - filtered_reference_[i]) : compared[i];
  }
  have_filtered_ = true;

  std::array<double, 4> cmd{};
  for (std::size_t i = 0; i < 4; ++i) {
    const double u = wheel_[i].step(filtered_reference_[i], filtered_[i], dt);
    const double lead = targets_fresh ? config_.accel_feedforward_s * in.targets.msg.accel_radps2[i] : 0.0;
    double c = (config_.feedforward ? reference[i] + lead : 0.0) + u;
    if (std::abs(c) > config_.max_wheel_speed_radps) {
      c = std::copysign(config_.max_wheel_speed_radps, c);
      out.conditions |= kSaturated;
    }
    cmd[i] = c;
    out.state.wheel[i] = control::to_msg(wheel_[i].state());
  }
  last_command_ = cmd;
  fill_commands(cmd, true, out);
  out.updated = true;
}

}  // namespace chassis::fuzzy_pid
