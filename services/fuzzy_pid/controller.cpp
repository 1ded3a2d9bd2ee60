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
  if (!(config_.transfer_accel_radps2 > 0)) config_.transfer_accel_radps2 = config_.stale_decel_radps2;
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
  // Whatever comes next starts from what the wheels do, over one period
  // (not over the whole hold).
  resume_ = true;
  last_update_ns_ = 0;
  transferring_ = false;
  tracking_ = false;
  transfer_ref_ = {};
  transfer_offset_ = {};
  gap_since_ns_ = {};
  integral_before_gap_ = {};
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
  if (tracking_) out.conditions |= kNotFollowing;  // until this update says otherwise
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
      // The body loop's integrators wait, too, while the wheels do not follow.
      control::Actuator hold;
      hold.hold_up = hold.hold_down = tracking_;
      *c[j] = body_[j].step(ref[j], meas[j], dt, hold);
      out.state.body[j] = control::to_msg(body_[j].state());
    }
    const auto dw = kinematics_.wheel_speeds(correction);
    for (std::size_t i = 0; i < 4; ++i) {
      reference[i] += dw.radps(static_cast<int>(i));
      compared[i] += dw.radps(static_cast<int>(i));
    }
  }

  // Do the wheels follow what they were commanded? A drive that reports a
  // fault, a quick stop or stale data does not; nor does a wheel further
  // from its command than a healthy drive's lag explains.
  constexpr std::uint32_t kNotDriving = msg::WHEEL_STATUS_FAULT | msg::WHEEL_STATUS_QUICK_STOP | msg::WHEEL_STATUS_STALE;
  // Integration holds beyond this fraction of the gap (tracking starts at the whole gap).
  constexpr double kHold = 0.5;
  std::array<double, 4> gap{};  // command - measured, of the command in force
  std::array<bool, 4> not_driving{};
  bool any_lost = false, all_close = true;
  for (std::size_t i = 0; i < 4; ++i) {
    gap[i] = resume_ ? 0.0 : last_command_[i] - ws.speed_radps[i];
    not_driving[i] = (ws.status[i] & kNotDriving) != 0;
    const bool follows = !not_driving[i] && std::abs(gap[i]) <= config_.follow_gap_radps;
    if (follows) {
      gap_since_ns_[i] = 0;
    } else if (gap_since_ns_[i] == 0) {
      gap_since_ns_[i] = now_ns;
    }
    // What the integrator held before the wheel stopped following (what it
    // gathered since then is windup, given back when tracking starts).
    if (std::abs(gap[i]) <= kHold * config_.follow_gap_radps && !not_driving[i]) {
      integral_before_gap_[i] = wheel_[i].pid().integral();
    }
    if (gap_since_ns_[i] != 0 && static_cast<double>(now_ns - gap_since_ns_[i]) * 1e-9 >= config_.follow_gap_s) {
      any_lost = true;
    }
    all_close = all_close && !not_driving[i] && std::abs(gap[i]) <= kHold * config_.follow_gap_radps;
  }
  if (any_lost && !tracking_) {
    tracking_ = true;
    for (std::size_t i = 0; i < 4; ++i) wheel_[i].reset(integral_before_gap_[i]);
  } else if (tracking_ && all_close) {
    tracking_ = false;
    transferring_ = true;  // back to the targets from where the wheels are
  }

  // The reference the wheels are driven to: the targets', except after a
  // hold or tracking, when it starts at the measured speeds: the difference
  // (the bump a transfer would be) then decays at most at the transfer rate
  // and slower as it nears zero (a first-order tail, kTransferTau: a ramp
  // that stops short at its end leaves the lagging wheels a kick that
  // overshoots), while the targets' own motion passes through unchanged.
  constexpr double kTransferTau = 0.3;  // s
  const double transfer_step = config_.transfer_accel_radps2 * dt;
  if (resume_) {
    for (std::size_t i = 0; i < 4; ++i) transfer_offset_[i] = ws.speed_radps[i] - compared[i];
    resume_ = false;
    transferring_ = true;
  }
  bool transfer = false;
  if (tracking_) {
    for (std::size_t i = 0; i < 4; ++i) transfer_offset_[i] = filtered_[i] - compared[i];
    transfer = true;
  } else if (transferring_) {
    bool reached = true;
    for (std::size_t i = 0; i < 4; ++i) {
      double& o = transfer_offset_[i];
      if (std::abs(o) <= transfer_step) {
        o = 0;  // within one cycle's step: arrived
      } else {
        o -= std::copysign(std::min(transfer_step, std::abs(o) * std::min(1.0, dt / kTransferTau)), o);
        reached = false;
      }
    }
    transfer = !reached;
    transferring_ = !reached;
  }
  if (!transfer) transfer_offset_ = {};
  for (std::size_t i = 0; i < 4; ++i) {
    reference[i] += transfer_offset_[i];
    compared[i] += transfer_offset_[i];
    transfer_ref_[i] = compared[i];
  }
  out.conditions = tracking_ ? out.conditions | kNotFollowing : out.conditions & ~kNotFollowing;

  for (std::size_t i = 0; i < 4; ++i) {
    filtered_reference_[i] =
        have_filtered_ ? filtered_reference_[i] + alpha * (compared[i] - filtered_reference_[i]) : compared[i];
  }
  have_filtered_ = true;

  std::array<double, 4> cmd{};
  for (std::size_t i = 0; i < 4; ++i) {
    // The acceleration lead belongs to the targets' motion, not to a transfer.
    const double lead =
        targets_fresh && !transfer ? config_.accel_feedforward_s * in.targets.msg.accel_radps2[i] : 0.0;
    const double ff = config_.feedforward ? reference[i] + lead : 0.0;
    // Anti-windup: the correction may move only within what leaves the
    // command inside the wheel limit, and does not integrate towards a
    // command the wheel is not following (docs/fuzzy_pid.md §7).
    control::Actuator a;
    a.lo = -config_.max_wheel_speed_radps - ff;
    a.hi = config_.max_wheel_speed_radps - ff;
    // While the transfer ramps the reference it is the ramp, not the
    // targets, the wheels lag behind: integrating that lag would be windup
    // of its own. The PIDs integrate again once the reference is the targets'.
    a.hold_up = transfer || not_driving[i] || gap[i] > kHold * config_.follow_gap_radps;
    a.hold_down = transfer || not_driving[i] || gap[i] < -kHold * config_.follow_gap_radps;
    const double u = wheel_[i].step(filtered_reference_[i], filtered_[i], dt, a);
    double c = ff + u;
    if (std::abs(c) > config_.max_wheel_speed_radps) {
      c = std::copysign(config_.max_wheel_speed_radps, c);
      out.conditions |= kSaturated;
    } else if (wheel_[i].state().saturated && (u >= a.hi || u <= a.lo)) {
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
