// The stack as a ROS 2 user meets it, proven without ROS: a cmd_vel publisher
// that knows nothing of the stack (samples serialised here by
// @foxglove/rosmsg2-serialization from the standard ROS definitions of
// @foxglove/rosmsg-msgs-common, published as raw bytes under the ROS type name
// by ros_probe) drives the simulated vehicle, and what the adapter publishes
// is captured raw and decoded by the same library from the same definitions.
//
//   node ros_wire.mjs --probe PATH/ros_probe [--stamped] [--speed 0.5]
//                     [--timeout-ms 250] [--decel 1.0] [--joints a,b,c,d]
//                     [--readers 1]
//
// --readers: how many readers of /cmd_vel and /reset there are on the ROS
// side (the adapter's, plus a recorder's if one runs): the publishers write
// only once all of them have matched, since a volatile sample reaches only
// the readers matched when it is written, and the adapter's may match last.
//
// DDS vendor and domain for ros_probe from the environment (CHASSIS_DDS,
// CHASSIS_DDS_DOMAIN: the adapter's ROS side). Checks, in order:
//   1. discovery: every adapter topic with its exact DDS name, type name, QoS;
//   2. every captured sample decodes, to values consistent with each other;
//   3. a reset on /reset, then cmd_vel at 20 Hz drives the vehicle (odom speed and pose);
//   4. silence: the last command holds for the planner's timeout, then the
//      vehicle stops within timeout + v / decel (+ slack for the chain);
//   5. NaN and absurd cmd_vel are refused with a diagnostic on /diagnostics
//      and the vehicle stays at rest.
// Prints one "OK ..." line per check and exits 0, or prints "FAIL ..." and
// exits 1.
import { spawn } from "node:child_process";
import { createInterface } from "node:readline";
import { MessageReader, MessageWriter } from "@foxglove/rosmsg2-serialization";
import common from "@foxglove/rosmsg-msgs-common";

const args = process.argv.slice(2);
const opt = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : dflt;
};
const probe = opt("--probe");
const stamped = args.includes("--stamped");
const speed = Number(opt("--speed", "0.5"));
const timeoutS = Number(opt("--timeout-ms", "250")) / 1000;
const decel = Number(opt("--decel", "1.0"));
const rosReaders = Number(opt("--readers", "1"));
const joints = opt("--joints", "wheel_1_joint,wheel_2_joint,wheel_3_joint,wheel_4_joint").split(",");
if (!probe) {
  console.error("usage: node ros_wire.mjs --probe PATH/ros_probe [--stamped] [--speed V]");
  process.exit(64);
}

const defs = common.ros2jazzy;
// The root definition and every one it uses, as the serialiser wants them.
function definitionsOf(rosName) {
  const out = [];
  const seen = new Set();
  const add = (name) => {
    if (seen.has(name)) return;
    seen.add(name);
    const d = defs[name];
    if (!d) throw new Error(`no standard definition for ${name}`);
    out.push(d);
    for (const f of d.definitions) if (f.isComplex) add(f.type);
  };
  add(rosName);
  return out;
}
// "nav_msgs::msg::dds_::Odometry_" -> "nav_msgs/Odometry", the DDS name ROS uses.
const rosNameOf = (ddsType) => ddsType.replace(/::msg::dds_::(\w+)_$/, "/$1");

let failed = 0;
const ok = (what) => console.log(`OK ${what}`);
const fail = (what) => {
  console.log(`FAIL ${what}`);
  ++failed;
};
const check = (cond, what) => (cond ? ok(what) : fail(what));
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const hex = (u8) => Buffer.from(u8).toString("hex");
const now = () => performance.now() / 1000;

// ---- capture: discovery and samples ---------------------------------------
const endpoints = [];
const samples = new Map(); // topic -> [{t, value}]
const readers = new Map();
const capture = spawn(probe, ["capture", "--prefix", "rt/", "--for-ms", "600000"], { stdio: ["ignore", "pipe", "inherit"] });
let decodeErrors = 0;
createInterface({ input: capture.stdout }).on("line", (line) => {
  if (!line.startsWith("{")) return;
  const m = JSON.parse(line);
  if (m.endpoint) {
    endpoints.push(m.endpoint);
    return;
  }
  try {
    if (!readers.has(m.type)) readers.set(m.type, new MessageReader(definitionsOf(rosNameOf(m.type))));
    const value = readers.get(m.type).readMessage(Buffer.from(m.cdr, "hex"));
    if (!samples.has(m.topic)) samples.set(m.topic, []);
    samples.get(m.topic).push({ t: now(), value });
  } catch (e) {
    if (decodeErrors++ < 5) fail(`${m.topic} (${m.type}): sample does not decode: ${e.message}`);
  }
});

// ---- publisher: cmd_vel as raw bytes ---------------------------------------
const cmdType = stamped ? "geometry_msgs::msg::dds_::TwistStamped_" : "geometry_msgs::msg::dds_::Twist_";
const writer = new MessageWriter(definitionsOf(stamped ? "geometry_msgs/TwistStamped" : "geometry_msgs/Twist"));
// A raw publisher of one topic (ros_probe publish): hex samples on its stdin.
function rawPublisher(topic, type) {
  const proc = spawn(probe, ["publish", "--topic", topic, "--type", type, "--depth", "10"], {
    stdio: ["pipe", "pipe", "inherit"],
  });
  const p = { proc, matched: 0, write: (bytes) => proc.stdin.write(hex(bytes) + "\n") };
  createInterface({ input: proc.stdout }).on("line", (line) => {
    const m = /^matched (\d+)/.exec(line);
    if (m) p.matched = Number(m[1]);
  });
  return p;
}
const publisher = rawPublisher("rt/cmd_vel", cmdType);
// The operator's reset, as `ros2 topic pub --once /reset std_msgs/msg/Bool "{data: true}"` sends it.
const resetPublisher = rawPublisher("rt/reset", "std_msgs::msg::dds_::Bool_");
const resetWriter = new MessageWriter(definitionsOf("std_msgs/Bool"));
let lastSent = 0;
function send(vx, vy, wz) {
  const twist = { linear: { x: vx, y: vy, z: 0 }, angular: { x: 0, y: 0, z: wz } };
  const t = Date.now();
  const msg = stamped
    ? { header: { stamp: { sec: Math.floor(t / 1000), nanosec: (t % 1000) * 1e6 }, frame_id: "base_link" }, twist }
    : twist;
  publisher.write(writer.writeMessage(msg));
  lastSent = now();
}
async function stream(vx, vy, wz, seconds) {
  const end = now() + seconds;
  while (now() < end) {
    send(vx, vy, wz);
    await sleep(50);
  }
}
const latest = (topic) => samples.get(topic)?.at(-1);
const odomSpeed = () => {
  const o = latest("rt/odom")?.value;
  return o ? Math.hypot(o.twist.twist.linear.x, o.twist.twist.linear.y) : NaN;
};
async function waitFor(cond, seconds) {
  const end = now() + seconds;
  while (now() < end) {
    if (cond()) return true;
    await sleep(20);
  }
  return cond();
}
function diagnosticsSince(t0) {
  const out = [];
  for (const s of samples.get("rt/diagnostics") ?? []) if (s.t >= t0) out.push(...s.value.status);
  return out;
}

try {
  // ---- 1. discovery ----------------------------------------------------------
  const expected = [
    ["writer", "rt/odom", "nav_msgs::msg::dds_::Odometry_", "reliable", "volatile"],
    ["writer", "rt/tf", "tf2_msgs::msg::dds_::TFMessage_", "reliable", "volatile"],
    ["writer", "rt/joint_states", "sensor_msgs::msg::dds_::JointState_", "reliable", "volatile"],
    ["writer", "rt/diagnostics", "diagnostic_msgs::msg::dds_::DiagnosticArray_", "reliable", "volatile"],
    ["writer", "rt/estop", "std_msgs::msg::dds_::Bool_", "reliable", "transient_local"],
    ["reader", "rt/cmd_vel", cmdType, "reliable", "volatile"],
    ["reader", "rt/reset", "std_msgs::msg::dds_::Bool_", "reliable", "volatile"],
  ];
  const found = (e) => endpoints.find((x) => x.kind === e[0] && x.topic === e[1] && x.alive && x.type === e[2]);
  await waitFor(() => expected.every(found), 30);
  for (const e of expected) {
    const x = found(e);
    if (!x) {
      fail(`discovery: no ${e[0]} of ${e[2]} on ${e[1]} (seen: ${JSON.stringify(endpoints.filter((y) => y.topic === e[1]))})`);
      continue;
    }
    check(x.reliability === e[3] && x.durability === e[4] && x.deadline_ns === 0 && x.partitions === 0,
          `discovery: ${e[0]} ${e[1]} ${e[2]} ${x.reliability} ${x.durability}, no deadline, default partition`);
  }

  // ---- 2. every topic decodes, consistently ----------------------------------
  await waitFor(() => ["rt/odom", "rt/tf", "rt/joint_states", "rt/diagnostics", "rt/estop"].every((t) => samples.has(t)), 20);
  // An odom and the tf of the same stamp: the adapter writes both from one
  // Odometry, but the two readers match at different moments and the newest
  // odom's tf may still be on the way, so look for a pair for a while.
  const sameStamp = (a, b) => a.sec === b.sec && a.nanosec === b.nanosec;
  const pair = () => {
    const tfs = (samples.get("rt/tf") ?? []).map((s) => s.value.transforms[0]);
    for (const o of [...(samples.get("rt/odom") ?? [])].reverse()) {
      const t = tfs.find((x) => sameStamp(x.header.stamp, o.value.header.stamp));
      if (t) return [o.value, t];
    }
    return null;
  };
  await waitFor(() => pair() !== null, 5);
  const odom = pair()?.[0] ?? latest("rt/odom")?.value;
  if (!odom) {
    fail("no odom sample decoded");
  } else {
    const q = odom.pose.pose.orientation;
    check(odom.header.frame_id === "odom" && odom.child_frame_id === "base_link" && odom.pose.pose.position.z === 0 &&
            Math.abs(Math.hypot(q.x, q.y, q.z, q.w) - 1) < 1e-9 && odom.pose.covariance.length === 36 &&
            odom.pose.covariance[0] > 0,
          "odom: frames odom -> base_link, planar pose, unit quaternion, 6x6 covariance");
    const same = pair()?.[1];
    check(same && same.header.frame_id === "odom" && same.child_frame_id === "base_link" &&
            same.transform.translation.x === odom.pose.pose.position.x && same.transform.rotation.w === q.w,
          "tf: odom -> base_link, the odometry's pose at the same stamp");
  }
  const js = latest("rt/joint_states")?.value;
  check(js && JSON.stringify(js.name) === JSON.stringify(joints) && js.position.length === 4 && js.velocity.length === 4 &&
          js.effort.length === 0,
        `joint_states: ${joints.join(", ")} with position and velocity`);
  // Before the ROS user's first reset the stack holds its start latch: the e-stop is engaged.
  check(latest("rt/estop")?.value.data === true, "estop: std_msgs/Bool true (the start latch, before any reset), latched");
  await waitFor(() => diagnosticsSince(0).some((s) => s.name.startsWith("chassis: planner@")), 5);
  const health = diagnosticsSince(0).filter((s) => s.name.startsWith("chassis: "));
  check(health.some((s) => s.name.startsWith("chassis: planner@") && s.level === 0 && s.message === "ready") &&
          health.some((s) => s.name === "chassis: e-stop" && s.level > 0),
        "diagnostics: services' health and the e-stop as DiagnosticStatus");

  // ---- 3. the operator's reset, then cmd_vel drives the vehicle -------------
  // A volatile sample reaches only the readers matched when it is written, and
  // "matched" may count the recorder's reader before the adapter's: press
  // again until /diagnostics says the press arrived (the stack side counts
  // the edges it got).
  await waitFor(() => resetPublisher.matched >= rosReaders, 10);
  let presses = 0, acked = false;
  const pressedAt = now();
  while (!acked && presses < 5) {
    const t0 = now();
    resetPublisher.write(resetWriter.writeMessage({ data: true }));
    ++presses;
    acked = await waitFor(() => diagnosticsSince(t0).some((s) => s.name.endsWith("reset.pressed") && s.level === 0), 2);
  }
  check(acked, `reset: std_msgs/Bool true on /reset acknowledged on /diagnostics (reset.pressed) after ${presses} press(es), ${(now() - pressedAt).toFixed(2)} s`);
  console.log(`RESET_PRESSES ${presses}`);
  await waitFor(() => publisher.matched >= rosReaders, 10);
  check(publisher.matched >= rosReaders, `cmd_vel: the raw publisher matched ${publisher.matched} of ${rosReaders} reader(s), the adapter's among them`);
  // After a reset motion resumes only once a zero Twist has let go of the
  // controls (services/ros_adapter/README.md): as Nav2 or teleop_twist_joy
  // do when idle, send zeros until the stack's /estop reads released. A
  // stream that starts at speed straight after the press may reach the
  // planner before the e-stop's release does, and is then held at rest.
  const releaseAt = now();
  let released = false;
  while (!released && now() - releaseAt < 10) {
    await stream(0, 0, 0, 0.1);
    released = latest("rt/estop")?.value.data === false;
  }
  check(released, `estop: std_msgs/Bool false after the reset and a zero cmd_vel, ${(now() - releaseAt).toFixed(2)} s`);
  await stream(0, 0, 0, 0.1);
  // Until the speed has held for a second (a loaded machine can stall the
  // publisher past the planner's timeout: that stop is reported, and the
  // stream goes on until the vehicle has driven steadily).
  const x0 = latest("rt/odom").value.pose.pose.position.x;
  const driveStart = now();
  let steadySince = null;
  while (now() - driveStart < 15) {
    await stream(speed, 0, 0, 0.1);
    const atSpeed = Math.abs(odomSpeed() - speed) < 0.1 * speed;
    steadySince = atSpeed ? steadySince ?? now() : null;
    if (steadySince !== null && now() - steadySince >= 1.0) break;
  }
  const v = odomSpeed();
  const x1 = latest("rt/odom").value.pose.pose.position.x;
  const timeouts = diagnosticsSince(driveStart).filter((s) => s.name.endsWith("operator_input.timeout")).length;
  check(steadySince !== null && x1 - x0 > speed,
        `cmd_vel ${speed} m/s: odom speed ${v.toFixed(3)} m/s, ${(x1 - x0).toFixed(2)} m driven in ${(now() - driveStart).toFixed(1)} s` +
          (timeouts ? ` (${timeouts} planner timeouts while the publisher stalled)` : ""));

  // ---- 4. silence --------------------------------------------------------------
  const silentAt = lastSent;
  await sleep(timeoutS * 1000 * 0.6);
  const held = odomSpeed();
  const stopped = await waitFor(() => odomSpeed() < 0.02, 5);
  const stopS = now() - silentAt;
  const bound = timeoutS + speed / decel + 0.35;
  check(held > 0.6 * speed, `silence: the last command holds during the timeout (${held.toFixed(3)} m/s at ${(timeoutS * 0.6).toFixed(2)} s)`);
  check(stopped && stopS <= bound, `silence: at rest ${stopS.toFixed(2)} s after the last cmd_vel (bound: timeout ${timeoutS} s + v/decel ${(speed / decel).toFixed(2)} s + 0.35 s = ${bound.toFixed(2)} s)`);
  console.log(`MEASURED stop_after_silence_s ${stopS.toFixed(3)}`);

  // ---- 5. NaN and absurd commands -------------------------------------------
  // From rest: let the wheels settle after the stop first.
  await sleep(1000);
  for (const [name, cmd, key, from = ""] of [
    ["NaN", [NaN, 0, 0], "cmd_vel.not_finite"],
    ["infinite yaw rate", [0, 0, Infinity], "cmd_vel.not_finite"],
    // Beyond the vehicle: refused at the adapter's own door (its `vehicle:`), never published.
    ["1e300 m/s", [1e300, 0, 0], "operator_input.velocity_range", "ros_adapter@"],
    ["50 m/s", [50, 0, 0], "operator_input.velocity_range", "ros_adapter@"],
  ]) {
    const t0 = now();
    await stream(cmd[0], cmd[1], cmd[2], 1.0);
    await sleep(300);
    const refusals = diagnosticsSince(t0).filter((s) => s.name.startsWith(from) && s.name.endsWith(key) && s.level === 2);
    const during = (samples.get("rt/odom") ?? []).filter((s) => s.t >= t0).map((s) => s.value);
    const maxSpeed = Math.max(...during.map((o) => Math.hypot(o.twist.twist.linear.x, o.twist.twist.linear.y)));
    const moved = during.length ? Math.hypot(during.at(-1).pose.pose.position.x - during[0].pose.pose.position.x,
                                             during.at(-1).pose.pose.position.y - during[0].pose.pose.position.y) : NaN;
    check(refusals.length > 0, `${name}: refused, /diagnostics has ERROR "${refusals[0]?.name}": ${refusals[0]?.message.slice(0, 120)}`);
    check(maxSpeed < 0.02 && moved < 0.01,
          `${name}: the vehicle stays at rest (odom speed at most ${maxSpeed.toFixed(4)} m/s, moved ${(moved * 1000).toFixed(1)} mm)`);
  }
  check(decodeErrors === 0, `every captured sample decoded (${[...samples.values()].reduce((n, s) => n + s.length, 0)} samples on ${samples.size} topics)`);
} catch (e) {
  fail(`exception: ${e.stack}`);
} finally {
  publisher.proc.stdin.end();
  resetPublisher.proc.stdin.end();
  capture.kill("SIGTERM");
  publisher.proc.kill("SIGTERM");
  resetPublisher.proc.kill("SIGTERM");
}
console.log(failed === 0 ? "ros wire: every check passed" : `ros wire: ${failed} checks failed`);
process.exit(failed === 0 ? 0 : 1);
