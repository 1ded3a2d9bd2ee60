// ros_adapter: the stack as a ROS 2 vehicle base, over plain DDS with ROS's
// names, types and QoS. In: cmd_vel (or sensor_msgs/Joy) as the operator's
// OperatorInput, which the planner judges. Out: odom, tf, joint_states,
// diagnostics, estop. See README.md.
#include <cstdlib>
#include <map>
#include <mutex>

#include "adapter.hpp"
#include "chassis/core/clock.hpp"
#include "chassis/core/exit_code.hpp"
#include "chassis/core/units.hpp"
#include "chassis/core/log.hpp"
#include "chassis/service/door.hpp"
#include "chassis/service/estop.hpp"
#include "chassis/service/service.hpp"
#include "chassis/service/topics.hpp"
#include "chassis/service/vehicle.hpp"
#include "convert.hpp"

namespace cs = chassis;
namespace ra = chassis::ros_adapter;
using namespace std::chrono_literals;

namespace {

// At most one sample per period of `rate_hz`, judged on CLOCK_MONOTONIC.
class RateLimit {
 public:
  explicit RateLimit(double rate_hz) : period_ns_(cs::units::s_to_ns(1.0 / rate_hz)) {}
  bool due(std::int64_t now_ns) {
    // A little early counts: a 100 Hz source decimated to 50 Hz keeps every
    // other sample despite jitter.
    if (now_ns - last_ns_ < period_ns_ - period_ns_ / 10) return false;
    last_ns_ = now_ns;
    return true;
  }

 private:
  std::int64_t period_ns_;
  std::int64_t last_ns_ = 0;
};

// The ROS participant: no partition (ROS uses none), ROS's domain, and no
// DDS Security even when the stack's participant runs it: ROS 2 nodes
// without SROS2 identities of this keystore could not authenticate, so a
// secured ROS side would hear nobody. The adapter's identity stays on its
// stack side, where the narrow door is (docs/security.md, "The ROS 2 adapter").
cs::dds::ParticipantOptions ros_participant_options(const cs::service::Service& s, const ra::Config& c,
                                                     const cs::dds::Participant& stack) {
  cs::dds::ParticipantOptions o = stack.options();
  o.partition.clear();
  o.security.reset();
  if (c.ros_domain) {
    o.domain_id = *c.ros_domain;
  } else if (const char* env = std::getenv("ROS_DOMAIN_ID"); env != nullptr && *env != '\0') {
    char* end = nullptr;
    const long d = std::strtol(env, &end, 10);
    if (*end != '\0' || d < 0 || d > 232) throw cs::dds::Error(std::string("ROS_DOMAIN_ID '") + env + "': not a domain id 0..232");
    o.domain_id = static_cast<std::uint32_t>(d);
  }
  if (!c.ros_vendor_config.empty()) {
    o.vendor_config = s.resolve_path(c.ros_vendor_config).string();
    o.vendor_config_dir.clear();
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  return cs::service::run(argc, argv, "ros_adapter", "ROS 2 on the wire: cmd_vel/joy in; odom, tf, joint_states, diagnostics out",
                          [](cs::service::Service& s) {
    const ra::Config c = ra::read_config(s.config());
    // OperatorInput's door rule (validate.hpp) with the vehicle's ranges, as
    // the planner applies it; without a vehicle file, finiteness, stick
    // ranges and enums only (the planner's limits still apply behind it).
    cs::service::InputLimits limits;
    if (!c.vehicle.empty()) {
      limits = cs::service::InputLimits::from_vehicle(
          cs::service::load_vehicle(cs::config::Node::load_file(s.resolve_path(c.vehicle))));
    }
    s.finish_config();
    auto& stack = s.participant();
    cs::dds::Participant ros(ros_participant_options(s, c, stack));
    cs::log::info("ROS side: domain %u, vendor %s%s%s", ros.options().domain_id,
                  std::string(cs::dds::to_string(ros.vendor())).c_str(),
                  c.ros_namespace.empty() ? "" : (", namespace " + c.ros_namespace).c_str(),
                  stack.secure() ? ", without DDS Security (the stack side is secured)" : "");
    if (stack.secure() && ros.options().domain_id == stack.options().domain_id) {
      cs::log::warn("the ROS side shares the secured stack's domain %u: give it a domain of its own (ros_domain or "
                    "ROS_DOMAIN_ID) so that unsecured ROS traffic stays off the vehicle's domain",
                    ros.options().domain_id);
    }

    // ---- in: the operator -------------------------------------------------
    std::mutex input_mutex;  // the OperatorInput writer and the Joy state
    auto operator_input = cs::topics::writer(stack, cs::topics::operator_input);
    // Everything the adapter writes goes through the door first: a refused
    // input is never published (an e-stop press in it still is, alone).
    auto publish = [&](cs::msg::OperatorInput in, const char* what) {
      in.header.source = stack.name();  // the writer stamps it too; the refusal names it
      const auto door = cs::service::at_the_door(in, limits);
      if (door.refusal) {
        s.diagnose(cs::msg::DiagnosticLevel::Error, door.refusal->key, 0, "%s: %s", what, door.refusal->message.c_str());
      }
      // True when `in` itself was written.
      if (!door.pass) return false;
      cs::msg::OperatorInput out = *door.pass;
      if (!operator_input.write(out)) {
        cs::log::warn("%s: OperatorInput not written", what);
        return false;
      }
      return !door.refusal;
    };
    auto pass_on = [&](const ra::Converted& r, const char* what) {
      if (r.refusal) {
        s.diagnose(cs::msg::DiagnosticLevel::Error, r.refusal->key, 0, "%s", r.refusal->message.c_str());
        return;
      }
      if (r.notice) s.diagnose(cs::msg::DiagnosticLevel::Warn, r.notice->key, 0, "%s", r.notice->message.c_str());
      publish(*r.input, what);
    };
    cs::dds::Reader<ra::ros::Twist> twist_reader;
    cs::dds::Reader<ra::ros::TwistStamped> twist_stamped_reader;
    cs::dds::Reader<ra::ros::Joy> joy_reader;
    ra::JoyInput joy(c.joy_mapping);
    if (c.cmd_vel_enabled && !c.cmd_vel_stamped) {
      twist_reader = cs::dds::Reader<ra::ros::Twist>(ros, c.cmd_vel.dds_name, c.cmd_vel.qos,
                                                     [&](const ra::ros::Twist& t, const cs::dds::SampleInfo&) {
        std::lock_guard lock(input_mutex);
        pass_on(ra::from_cmd_vel(t, std::nullopt, cs::clock::wall_ns(), c.cmd_vel_rules), "cmd_vel");
      });
    } else if (c.cmd_vel_enabled) {
      twist_stamped_reader = cs::dds::Reader<ra::ros::TwistStamped>(
          ros, c.cmd_vel.dds_name, c.cmd_vel.qos, [&](const ra::ros::TwistStamped& t, const cs::dds::SampleInfo&) {
            std::lock_guard lock(input_mutex);
            pass_on(ra::from_cmd_vel(t.twist, ra::from_ros_time(t.header.stamp), cs::clock::wall_ns(), c.cmd_vel_rules),
                    "cmd_vel");
          });
    }
    if (c.joy_enabled) {
      joy_reader = cs::dds::Reader<ra::ros::Joy>(ros, c.joy.dds_name, c.joy.qos,
                                                 [&](const ra::ros::Joy& j, const cs::dds::SampleInfo&) {
        std::lock_guard lock(input_mutex);
        pass_on(joy.on_joy(j, cs::clock::monotonic_ns()), "joy");
      });
    }

    cs::dds::Reader<ra::ros::Bool> reset_reader;
    if (c.reset_enabled) {
      reset_reader = cs::dds::Reader<ra::ros::Bool>(ros, c.reset.dds_name, c.reset.qos,
                                                    [&](const ra::ros::Bool& b, const cs::dds::SampleInfo&) {
        if (!b.data) return;
        std::lock_guard lock(input_mutex);
        bool sent = true;
        for (const cs::msg::OperatorInput& in : ra::reset_press()) sent = publish(in, "reset") && sent;
        // Seen on /diagnostics too: the ROS user learns the press arrived.
        if (sent) {
          s.diagnose(cs::msg::DiagnosticLevel::Info, "reset.pressed", 0, "reset pressed on %s", c.reset.ros_name.c_str());
        } else {
          cs::log::warn("%s: reset pressed, OperatorInput not written", c.reset.ros_name.c_str());
        }
      });
    }

    // ---- out: what the stack knows -----------------------------------------
    cs::dds::Writer<ra::ros::Odometry> odom(ros, c.odom.dds_name, c.odom.qos);
    cs::dds::Writer<ra::ros::TFMessage> tf;
    if (c.tf_enabled) tf = cs::dds::Writer<ra::ros::TFMessage>(ros, c.tf.dds_name, c.tf.qos);
    RateLimit odom_rate(c.odom_rate_hz);
    auto odometry = cs::topics::reader(stack, cs::topics::odometry,
                                       [&](const cs::msg::Odometry& o, const cs::dds::SampleInfo&) {
      if (!odom_rate.due(cs::clock::monotonic_ns())) return;
      auto m = ra::to_ros(o, c.odom_out);
      odom.write(m);
      if (tf) {
        auto t = ra::to_tf(o, c.odom_out);
        tf.write(t);
      }
    });

    cs::dds::Writer<ra::ros::JointState> joints;
    cs::dds::Reader<cs::msg::WheelState> wheel_state;
    RateLimit joint_rate(c.joint_states_rate_hz);
    if (c.joint_states_enabled) {
      joints = cs::dds::Writer<ra::ros::JointState>(ros, c.joint_states.dds_name, c.joint_states.qos);
      wheel_state = cs::topics::reader(stack, cs::topics::wheel_state,
                                       [&](const cs::msg::WheelState& w, const cs::dds::SampleInfo&) {
        if (!joint_rate.due(cs::clock::monotonic_ns())) return;
        auto m = ra::to_ros(w, c.joint_names);
        joints.write(m);
      });
    }

    // Diagnostics: each of the stack's Diagnostics as it comes; every period
    // the services' health and the e-stop, so a ROS diagnostics monitor sees a
    // live, complete picture (and marks a silent service stale).
    std::mutex diag_mutex;  // the diagnostics writer, the health table, the e-stop writer
    cs::dds::Writer<ra::ros::DiagnosticArray> diagnostics(ros, c.diagnostics.dds_name, c.diagnostics.qos);
    auto publish_statuses = [&](std::vector<ra::ros::DiagnosticStatus> st) {
      ra::ros::DiagnosticArray a;
      a.header.stamp = ra::to_ros_time(cs::clock::wall_ns());
      a.status = std::move(st);
      diagnostics.write(a);
    };
    auto stack_diagnostics = cs::topics::reader(stack, cs::topics::diagnostics,
                                                [&](const cs::msg::Diagnostic& d, const cs::dds::SampleInfo&) {
      std::lock_guard lock(diag_mutex);
      publish_statuses({ra::to_ros(d, c.hardware_id)});
    });
    struct Health {
      cs::msg::ServiceStatus status;
      std::int64_t rx_ns = 0;
    };
    std::map<std::string, Health> health;  // by "<service>@<host>"
    auto service_status = cs::dds::Reader<cs::msg::ServiceStatus>(
        stack, cs::topics::service_status.name, cs::topics::service_status.qos.with_depth(64),
        [&](const cs::msg::ServiceStatus& st, const cs::dds::SampleInfo&) {
          std::lock_guard lock(diag_mutex);
          health[st.header.source.str()] = {st, cs::clock::monotonic_ns()};
        });

    cs::dds::Writer<ra::ros::Bool> estop_out(ros, c.estop.dds_name, c.estop.qos);
    auto publish_estop = [&](bool engaged) {
      ra::ros::Bool b;
      b.data = engaged;
      estop_out.write(b);
    };
    cs::service::EStopMonitor estop(stack, [&](bool engaged, const std::string& why) {
      std::lock_guard lock(diag_mutex);
      publish_estop(engaged);
      publish_statuses({ra::estop_status(engaged, why, c.hardware_id)});
    });
    {
      std::lock_guard lock(diag_mutex);
      publish_estop(estop.engaged());
    }

    std::string in_topics = c.cmd_vel_enabled ? c.cmd_vel.ros_name + (c.cmd_vel_stamped ? " (TwistStamped)" : " (Twist)")
                            : c.joy_enabled   ? c.joy.ros_name + " (Joy)"
                                              : std::string("no operator");
    if (c.reset_enabled) in_topics += ", " + c.reset.ros_name + " (Bool)";
    std::string out_topics = c.odom.ros_name;
    if (c.tf_enabled) out_topics += ", " + c.tf.ros_name;
    if (c.joint_states_enabled) out_topics += ", " + c.joint_states.ros_name;
    out_topics += ", " + c.diagnostics.ros_name + ", " + c.estop.ros_name;
    cs::log::info("ROS topics: %s in; out %s", in_topics.c_str(), out_topics.c_str());
    s.ready();
    const auto period = std::chrono::milliseconds(cs::units::ns_to_ms_ceil(c.diagnostics_period_ns));
    while (!s.wait_for_stop(period)) {
      std::lock_guard lock(diag_mutex);
      const std::int64_t now = cs::clock::monotonic_ns();
      std::vector<ra::ros::DiagnosticStatus> st;
      for (const auto& [name, h] : health) {
        // Reports come about once a second: three missed is stale.
        st.push_back(ra::to_ros(h.status, c.hardware_id, now - h.rx_ns > 3 * cs::units::kNsPerS));
      }
      st.push_back(ra::estop_status(estop.engaged(), estop.reason(), c.hardware_id));
      publish_statuses(std::move(st));
    }
    return cs::exit_code::kOk;
  });
}
