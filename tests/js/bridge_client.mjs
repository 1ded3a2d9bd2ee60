// A real Foxglove WebSocket client (@foxglove/ws-protocol's FoxgloveClient
// over `ws`) against the bridge (services/bridge), with the libraries
// Foxglove itself decodes with (@foxglove/omgidl-parser,
// @foxglove/omgidl-serialization). Run by tests/integration/bridge_stack_test.cpp.
//
//   node bridge_client.mjs check URL --expected FILE [--require T,...] [--require-messages T,...]
//                              [--layout FILE] [--seconds S]
//       lists the channels (each `cdr` with an `omgidl` schema that parses),
//       checks every message path of the Foxglove layout against them,
//       subscribes to every channel and decodes every message; those of
//       logger_traffic's test/* topics must hold the values it published
//       (EXPECTED.jsonl) with no gap, the others must decode with their
//       writers' sequence numbers rising; time messages must come and agree
//       with this machine's clock.
//   node bridge_client.mjs drive URL --schema FILE
//       client publish on: OperatorInput without the deadman leaves the
//       vehicle still, with it (CDR, then JSON) drives it, letting go stops
//       it; a second client is refused while the first drives.
//   node bridge_client.mjs absurd URL --schema FILE
//       client publish on: OperatorInput that breaks its door rule (50 m/s,
//       a NaN stick, deadman held) is answered with an error status saying
//       why, and the vehicle stays still.
//   node bridge_client.mjs refused URL --schema FILE
//       client publish off: no clientPublish capability, the advertisement
//       and the messages are refused with an error status, the vehicle stays still.
//   node bridge_client.mjs replay URL --from NS --to NS [--seconds S]
//       while a recording of [NS, NS] (log time) is replayed: the bridge's
//       time messages and the replayed messages' timestamps are on the
//       recording's clock, inside that span and moving forward, not this
//       machine's clock.
//   node bridge_client.mjs tls wss://... --ca FILE
//       over TLS, trusting only the certificate FILE: the handshake, the
//       serverInfo, the channels, and the status page over https.
//   node bridge_client.mjs watch URL [--seconds S]
//       subscribes to every channel as it is advertised, again after it
//       comes back; prints `advertise T`, `unadvertise T`, `flowing T N`
//       (first message after the N-th subscription) and `counts ...` each
//       second, until S seconds or the connection closes (exit 1).
//
// Exit status 0 when every check held, 1 otherwise (the failures on stderr).
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader, MessageWriter } from "@foxglove/omgidl-serialization";
import { parse as parseRosMsg } from "@foxglove/rosmsg";
import { MessageReader as Ros2MessageReader } from "@foxglove/rosmsg2-serialization";
// CommonJS whose named exports Node cannot see statically: taken from the default export.
import wsProtocol from "@foxglove/ws-protocol";
import { readFile } from "node:fs/promises";
import { WebSocket } from "ws";

const { FoxgloveClient } = wsProtocol;

import { compare, Failures, readExpected, takeByValue } from "./expected_values.mjs";

const [mode, url, ...rest] = process.argv.slice(2);
const opt = (name, fallback) => {
  const i = rest.indexOf(name);
  return i >= 0 ? rest[i + 1] : fallback;
};
if (!mode || !url) {
  console.error("usage: node bridge_client.mjs check|drive|absurd|refused|watch URL [options]");
  process.exit(64);
}
const failures = new Failures("FAIL");
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const nowNs = () => BigInt(Date.now()) * 1000000n;

// One connection, with what it learnt.
function connect(name, options = {}) {
  const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL], options) });
  const state = { client, channels: new Map(), statuses: [], serverInfo: null, closed: false, times: [] };
  state.opened = new Promise((resolve, reject) => {
    client.on("serverInfo", (info) => {
      state.serverInfo = info;
      resolve();
    });
    client.on("error", (e) => reject(new Error(`${name}: ${e?.message ?? e}`)));
  });
  client.on("advertise", (list) => {
    for (const c of list) state.channels.set(c.id, c);
    state.onAdvertise?.(list);
  });
  client.on("unadvertise", (ids) => {
    for (const id of ids) {
      const c = state.channels.get(id);
      state.channels.delete(id);
      state.onUnadvertise?.(id, c);
    }
  });
  client.on("status", (s) => state.statuses.push(s));
  client.on("time", (t) => state.times.push(t.timestamp));
  client.on("close", () => {
    state.closed = true;
  });
  return state;
}

// As Foxglove decodes a channel: omgidl (the stack's types) or ros2msg (ROS
// types, whose first definition is the type's own).
function decoderFor(channel) {
  if (channel.encoding === "cdr" && channel.schemaEncoding === "omgidl") {
    const parsed = parseIDL(channel.schema);
    return { reader: new MessageReader(channel.schemaName, parsed), defs: new Map(parsed.map((d) => [d.name, d])) };
  }
  if (channel.encoding === "cdr" && channel.schemaEncoding === "ros2msg") {
    const parsed = parseRosMsg(channel.schema, { ros2: true });
    const defs = new Map(parsed.map((d, i) => [i === 0 ? channel.schemaName : d.name, d]));
    return { reader: new Ros2MessageReader(parsed), defs, ros: true };
  }
  failures.fail(`${channel.topic}: encoding ${channel.encoding}, schema encoding ${channel.schemaEncoding}`);
  return null;
}

// The field path `wheel[2].kp` resolves in `typeName`'s definition.
function resolves(defs, typeName, path) {
  let type = typeName;
  for (const part of path.split(".")) {
    const m = /^([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?$/.exec(part);
    if (!m) return `'${part}' is not a field name`;
    const field = defs.get(type)?.definitions?.find((f) => f.name === m[1] && !f.isConstant);
    if (!field) return `${type} has no field '${m[1]}'`;
    if (m[2] !== undefined) {
      if (!field.isArray) return `${type}.${m[1]} is no array`;
      if (field.arrayLength !== undefined && Number(m[2]) >= field.arrayLength) return `${type}.${m[1]}[${m[2]}] is out of range`;
    }
    type = field.type;
  }
  return null;
}

// Every message path in a Foxglove layout: Plot series and x axes, state
// transitions, raw messages.
function layoutPaths(layout) {
  const out = [];
  for (const [panel, cfg] of Object.entries(layout.configById)) {
    for (const p of cfg.paths ?? []) out.push({ panel, path: p.value });
    if (cfg.xAxisPath) out.push({ panel, path: cfg.xAxisPath.value });
    if (cfg.topicPath) out.push({ panel, path: cfg.topicPath });
  }
  return out;
}

async function check() {
  const require = (opt("--require", "") || "").split(",").filter(Boolean);
  const requireMessages = (opt("--require-messages", "") || "").split(",").filter(Boolean);
  const seconds = Number(opt("--seconds", "6"));
  const s = connect("check");
  await s.opened;
  if (!s.serverInfo.capabilities.includes("time")) failures.fail("serverInfo lacks the time capability");
  const decoders = new Map(); // channel id -> decoder
  const subs = new Map(); // subscription id -> channel
  const subscribeNew = () => {
    for (const [id, c] of s.channels) {
      if (decoders.has(id)) continue;
      const d = decoderFor(c);
      decoders.set(id, d);
      if (d) subs.set(s.client.subscribe(id), c);
    }
  };
  s.onAdvertise = subscribeNew;
  // The stack's topics first, then logger_traffic's.
  const until = Date.now() + 10000;
  while (Date.now() < until && !require.every((t) => [...s.channels.values()].some((c) => c.topic === t))) await sleep(100);
  for (const t of require) {
    if (![...s.channels.values()].some((c) => c.topic === t)) failures.fail(`no channel for ${t}`);
  }
  subscribeNew();

  if (opt("--layout")) {
    const layout = JSON.parse(await readFile(opt("--layout"), "utf8"));
    for (const { panel, path } of layoutPaths(layout)) {
      const channel = [...s.channels.values()]
        .filter((c) => path === c.topic || path.startsWith(c.topic + "."))
        .sort((a, b) => b.topic.length - a.topic.length)[0];
      if (!channel) {
        failures.fail(`layout ${panel}: '${path}' names no advertised topic`);
        continue;
      }
      if (path === channel.topic) continue;
      const why = resolves(decoders.get(channel.id).defs, channel.schemaName, path.slice(channel.topic.length + 1));
      if (why) failures.fail(`layout ${panel}: '${path}': ${why}`);
    }
    console.log(`OK layout: ${layoutPaths(layout).length} message paths resolve against the advertised schemas`);
  }

  const perTopic = new Map();
  const received = [];
  const lastSeq = new Map(); // topic#source -> seq
  let decoded = 0;
  let latestStamp = 0n;
  s.client.on("message", ({ subscriptionId, timestamp, data }) => {
    const c = subs.get(subscriptionId);
    if (!c) return failures.fail(`message on unknown subscription ${subscriptionId}`);
    const d = decoders.get(c.id);
    let value;
    try {
      value = d.reader.readMessage(data);
    } catch (e) {
      return failures.fail(`${c.topic}: does not decode: ${e.message}`);
    }
    ++decoded;
    if (timestamp > latestStamp) latestStamp = timestamp;
    perTopic.set(c.topic, (perTopic.get(c.topic) ?? 0) + 1);
    if (d.ros) {
      // ROS types carry no sequence number: matched by value afterwards.
      if (c.topic.startsWith("test/")) received.push({ c, value });
      return;
    }
    const seq = value.header.seq;
    const key = `${c.topic}#${value.header.source}`;
    const prev = lastSeq.get(key);
    if (c.topic.startsWith("test/")) {
      // Compared with what was published once the publisher is done.
      received.push({ c, seq, value });
      // Reliable, 20 Hz, far inside the budget: nothing may be missing.
      if (prev !== undefined && seq !== prev + 1n) failures.fail(`${c.topic}: seq ${seq} after ${prev}`);
    } else if (prev !== undefined && seq <= prev) {
      failures.fail(`${key}: seq ${seq} after ${prev}`);
    }
    lastSeq.set(key, seq);
  });
  await sleep(seconds * 1000);

  const expected = await readExpected(opt("--expected"));
  for (const { c, seq, value } of received) {
    const { defs, ros } = decoders.get(c.id);
    const key = ros ? c.topic : `${c.topic}#${seq}`;
    const e = ros ? takeByValue(expected, c.topic, value, defs, c.schemaName) : expected.bySeq.get(key);
    if (!e) {
      failures.fail(`${key}: received but never published`);
      continue;
    }
    if (e.type !== c.schemaName) failures.fail(`${c.topic}: schema ${c.schemaName}, published as ${e.type}`);
    compare(failures, key, e.value, value, defs, c.schemaName);
  }
  const testTopics = [...new Set([...expected.bySeq.values()].map((e) => e.topic)), ...expected.byValue.keys()];
  for (const t of testTopics) {
    const n = perTopic.get(t) ?? 0;
    if (n < 20) failures.fail(`${t}: ${n} messages decoded, at least 20 expected`);
  }
  for (const t of requireMessages) if (!(perTopic.get(t) > 0)) failures.fail(`${t}: no message received`);
  if (s.times.length < seconds) failures.fail(`${s.times.length} time messages in ${seconds} s`);
  const drift = Number(nowNs() - s.times.at(-1)) / 1e9;
  if (!(Math.abs(drift) < 1.0)) failures.fail(`the bridge's time is ${drift.toFixed(3)} s from this machine's clock`);
  const age = Number(nowNs() - latestStamp) / 1e9;
  if (!(Math.abs(age) < 2.0)) failures.fail(`the newest message's timestamp is ${age.toFixed(3)} s old`);
  for (const st of s.statuses) if (st.level === 2) failures.fail(`error status from the bridge: ${st.message}`);
  console.log(`OK ${s.channels.size} channels, ${decoded} messages decoded on ${perTopic.size} topics, ` +
              `${testTopics.length} test topics as published, ${s.times.length} time messages`);
  s.client.close();
}

// Odometry as the bridge forwards it.
function watchOdometry(s) {
  const od = { vx: null, count: 0 };
  const sub = new Map();
  const subscribe = () => {
    for (const [id, c] of s.channels) {
      if (c.topic !== "chassis/odometry" || [...sub.values()].includes(id)) continue;
      const d = decoderFor(c);
      sub.set(s.client.subscribe(id), id);
      od.reader = d.reader;
    }
  };
  s.onAdvertise = subscribe;
  subscribe();
  s.client.on("message", ({ subscriptionId, data }) => {
    if (!sub.has(subscriptionId)) return;
    od.vx = od.reader.readMessage(data).vx_mps;
    ++od.count;
  });
  return od;
}

async function operatorWriter() {
  const schema = await readFile(opt("--schema"), "utf8");
  const writer = new MessageWriter("chassis::OperatorInput", parseIDL(schema));
  const base = {
    header: { stamp_ns: 0n, seq: 0n, source: "" }, input: 1, stick_x: 0, stick_y: 0, stick_yaw: 0, deadman: false,
    turbo: false, estop: false, reset: false, mode: 1, oblique_angle_rad: 0, path_name: "", direct_velocity: false,
    vx_mps: 0, vy_mps: 0, wz_radps: 0, buttons: 0,
  };
  return (fields) => writer.writeMessage({ ...base, ...fields });
}

async function waitFor(what, cond, ms) {
  const until = Date.now() + ms;
  while (Date.now() < until) {
    if (cond()) return true;
    await sleep(20);
  }
  failures.fail(what);
  return false;
}

// Sends `make()` at 20 Hz for `ms`, checking `during` between sends.
async function stream(send, ms, during) {
  const until = Date.now() + ms;
  while (Date.now() < until) {
    send();
    during?.();
    await sleep(50);
  }
}

async function drive() {
  const encode = await operatorWriter();
  const s = connect("driver");
  await s.opened;
  if (!s.serverInfo.capabilities.includes("clientPublish")) failures.fail("client publish on, yet no clientPublish capability");
  if (!s.serverInfo.supportedEncodings?.includes("cdr")) failures.fail("cdr is not among the supported encodings");
  const od = watchOdometry(s);
  await waitFor("no odometry through the bridge", () => od.count > 5, 10000);
  const cdr = s.client.advertise({ topic: "chassis/operator_input", encoding: "cdr", schemaName: "chassis::OperatorInput" });
  // The reset edge a stack that latches its start may want, then no deadman: still.
  await stream(() => s.client.sendMessage(cdr, encode({ reset: true })), 150);
  let moved = 0;
  await stream(() => s.client.sendMessage(cdr, encode({ stick_x: 0.8 })), 1500, () => {
    moved = Math.max(moved, Math.abs(od.vx));
  });
  if (moved > 0.03) failures.fail(`without the deadman the vehicle moved (${moved.toFixed(3)} m/s)`);
  console.log(`OK deadman released: vehicle still (|vx| <= ${moved.toFixed(3)} m/s)`);

  // A second client may not drive while the first does.
  const other = connect("second");
  await other.opened;
  other.client.advertise({ topic: "chassis/operator_input", encoding: "json", schemaName: "chassis::OperatorInput" });

  // Deadman held: it drives.
  let fastest = 0;
  await stream(() => s.client.sendMessage(cdr, encode({ stick_x: 0.8, deadman: true })), 4000, () => {
    fastest = Math.max(fastest, od.vx);
  });
  if (!(fastest > 0.2)) failures.fail(`with the deadman (CDR) the vehicle reached only ${fastest.toFixed(3)} m/s`);
  else console.log(`OK OperatorInput (cdr) drives the vehicle: ${fastest.toFixed(3)} m/s`);
  const refusedSecond = other.statuses.find((st) => st.level === 2 && /is driving/.test(st.message));
  if (!refusedSecond) failures.fail("a second client was not refused while the first drove");
  else console.log(`OK second client refused: ${refusedSecond.message}`);
  other.client.close();

  // The same from JSON, as Foxglove's publish panel sends it.
  const json = s.client.advertise({ topic: "chassis/operator_input", encoding: "json", schemaName: "chassis::OperatorInput" });
  s.client.unadvertise(cdr);
  const text = new TextEncoder();
  let slowest = Infinity;
  await stream(() => s.client.sendMessage(json, text.encode(JSON.stringify({ stick_x: 0.8, deadman: true, mode: "MODE_OMNI", input: "INPUT_JOYSTICK" }))),
               1500, () => { slowest = Math.min(slowest, od.vx); });
  if (!(slowest > 0.2)) failures.fail(`driving on with JSON the vehicle slowed to ${slowest.toFixed(3)} m/s`);
  else console.log(`OK OperatorInput (json) keeps it driving: >= ${slowest.toFixed(3)} m/s`);

  // Letting go (unadvertise): the bridge releases the deadman; the vehicle stops.
  const released = Date.now();
  s.client.unadvertise(json);
  if (await waitFor("the vehicle did not stop after the client let go", () => Math.abs(od.vx) < 0.03, 3000)) {
    console.log(`OK let go: at rest after ${((Date.now() - released) / 1000).toFixed(2)} s`);
  }
  for (const st of s.statuses) if (st.level === 2) failures.fail(`error status to the driving client: ${st.message}`);
  s.client.close();
}

async function absurd() {
  const encode = await operatorWriter();
  const s = connect("absurd");
  await s.opened;
  const od = watchOdometry(s);
  await waitFor("no odometry through the bridge", () => od.count > 5, 10000);
  const cdr = s.client.advertise({ topic: "chassis/operator_input", encoding: "cdr", schemaName: "chassis::OperatorInput" });
  const bad = [
    ["50 m/s", { direct_velocity: true, vx_mps: 50, deadman: true }, /velocity \(50 m\/s.*beyond the limits/],
    ["a NaN stick", { stick_x: NaN, deadman: true }, /stick_x = -?nan is not finite/],
  ];
  let moved = 0;
  let i = 0;
  await stream(() => s.client.sendMessage(cdr, encode(bad[i++ % bad.length][1])), 2000, () => {
    moved = Math.max(moved, Math.abs(od.vx));
  });
  await sleep(200);
  if (moved > 0.03) failures.fail(`refused input, yet the vehicle moved (${moved.toFixed(3)} m/s)`);
  const errors = s.statuses.filter((st) => st.level === 2).map((st) => st.message);
  for (const [name, , why] of bad) {
    const answer = errors.find((m) => /OperatorInput refused, not published/.test(m) && why.test(m));
    if (!answer) failures.fail(`${name}: no refusal status saying why; statuses: ${JSON.stringify(errors.slice(0, 4))}`);
    else console.log(`OK ${name} refused: "${answer}"`);
  }
  console.log(`OK vehicle still (|vx| <= ${moved.toFixed(3)} m/s), ${i} messages sent, ${errors.length} error statuses`);
  s.client.close();
}

async function refused() {
  const encode = await operatorWriter();
  const s = connect("refused");
  await s.opened;
  if (s.serverInfo.capabilities.includes("clientPublish")) failures.fail("client publish off, yet the clientPublish capability");
  const od = watchOdometry(s);
  await waitFor("no odometry through the bridge", () => od.count > 5, 10000);
  const cdr = s.client.advertise({ topic: "chassis/operator_input", encoding: "cdr", schemaName: "chassis::OperatorInput" });
  let moved = 0;
  await stream(() => s.client.sendMessage(cdr, encode({ stick_x: 0.8, deadman: true })), 2500, () => {
    moved = Math.max(moved, Math.abs(od.vx));
  });
  if (moved > 0.03) failures.fail(`client publish off, yet the vehicle moved (${moved.toFixed(3)} m/s)`);
  const errors = s.statuses.filter((st) => st.level === 2).map((st) => st.message);
  if (!errors.some((m) => /client publish is off/.test(m))) failures.fail(`no refusal status; statuses: ${JSON.stringify(errors)}`);
  console.log(`OK refused (${errors.length} error statuses, e.g. "${errors[0]}"); vehicle still (|vx| <= ${moved.toFixed(3)} m/s)`);
  s.client.close();
}

async function replay() {
  const from = BigInt(opt("--from")), to = BigInt(opt("--to"));
  const seconds = Number(opt("--seconds", "8"));
  const s = connect("replay");
  await s.opened;
  const subs = new Set();
  const subscribe = () => {
    for (const [id, c] of s.channels) {
      if (!c.topic.startsWith("test/") || subs.has(id)) continue;
      subs.add(id);
      s.client.subscribe(id);
    }
  };
  s.onAdvertise = subscribe;
  subscribe();
  console.log("subscribed");
  // Frames arrive in the order the bridge sent them: once it has sent a time
  // on the recording's clock, every replayed message must be on it too.
  const inside = (t) => t >= from - 1000000000n && t <= to + 1000000000n;
  const stamps = [];
  let onRecordingClock = false;
  s.client.on("time", ({ timestamp }) => {
    onRecordingClock = inside(timestamp);
  });
  s.client.on("message", ({ timestamp }) => {
    if (onRecordingClock) stamps.push(timestamp);
  });
  await sleep(seconds * 1000);
  const replayTimes = s.times.filter(inside);
  if (replayTimes.length < 5) failures.fail(`${replayTimes.length} time messages on the recording's clock (of ${s.times.length})`);
  for (let i = 1; i < replayTimes.length; ++i) {
    if (replayTimes[i] < replayTimes[i - 1]) failures.fail(`time went back: ${replayTimes[i]} after ${replayTimes[i - 1]}`);
  }
  if (stamps.length < 20) failures.fail(`${stamps.length} replayed messages received`);
  const outside = stamps.filter((t) => !inside(t));
  if (outside.length > 0) failures.fail(`${outside.length} of ${stamps.length} replayed messages stamped outside the recording`);
  const ahead = Number(nowNs() - (replayTimes.at(-1) ?? 0n)) / 1e9;
  console.log(`OK replay: ${replayTimes.length} time messages and ${stamps.length} messages on the recording's clock ` +
              `(${ahead.toFixed(1)} s behind this machine's)`);
  s.client.close();
}

async function tls() {
  const ca = await readFile(opt("--ca"));
  const s = connect("tls", { ca });
  await s.opened;
  await waitFor("no channel advertised over TLS", () => s.channels.size > 0, 10000);
  const https = await import("node:https");
  const page = await new Promise((resolve, reject) => {
    const u = new URL(url.replace(/^wss:/, "https:") + "/status.json");
    https.get(u, { ca }, (res) => {
      let body = "";
      res.on("data", (d) => (body += d));
      res.on("end", () => resolve({ status: res.statusCode, body }));
    }).on("error", reject);
  });
  if (page.status !== 200) failures.fail(`https status page: HTTP ${page.status}`);
  const st = JSON.parse(page.body);
  if (!st.bridge) failures.fail("https status page without the bridge's name");
  console.log(`OK TLS: ${s.channels.size} channels over wss, status page of ${st.bridge} over https`);
  s.client.close();
}

async function watch() {
  const seconds = Number(opt("--seconds", "120"));
  const s = connect("watch");
  await s.opened;
  const subs = new Map(); // subscription -> channel
  const generation = new Map(); // topic -> subscriptions so far
  const flowing = new Set(); // subscriptions that delivered
  const counts = new Map();
  const readers = new Map();
  const subscribe = (list) => {
    for (const c of list) {
      console.log(`advertise ${c.topic} ${c.id}`);
      readers.set(c.id, decoderFor(c)?.reader);
      subs.set(s.client.subscribe(c.id), c);
      generation.set(c.topic, (generation.get(c.topic) ?? 0) + 1);
    }
  };
  s.onAdvertise = subscribe;
  subscribe([...s.channels.values()]);
  s.onUnadvertise = (id, c) => {
    console.log(`unadvertise ${c?.topic} ${id}`);
    for (const [sub, ch] of subs) if (ch.id === id) subs.delete(sub);
  };
  s.client.on("message", ({ subscriptionId, data }) => {
    const c = subs.get(subscriptionId);
    if (!c) return;
    try {
      readers.get(c.id)?.readMessage(data);
    } catch (e) {
      failures.fail(`${c.topic}: does not decode: ${e.message}`);
    }
    counts.set(c.topic, (counts.get(c.topic) ?? 0) + 1);
    if (!flowing.has(subscriptionId)) {
      flowing.add(subscriptionId);
      console.log(`flowing ${c.topic} ${generation.get(c.topic)}`);
    }
  });
  const until = Date.now() + seconds * 1000;
  while (Date.now() < until && !s.closed) {
    await sleep(1000);
    console.log("counts " + [...counts].map(([t, n]) => `${t}=${n}`).join(","));
  }
  if (s.closed) failures.fail("the bridge closed the connection");
  s.client.close();
}

try {
  if (mode === "check") await check();
  else if (mode === "drive") await drive();
  else if (mode === "refused") await refused();
  else if (mode === "absurd") await absurd();
  else if (mode === "watch") await watch();
  else if (mode === "replay") await replay();
  else if (mode === "tls") await tls();
  else {
    console.error(`unknown mode ${mode}`);
    process.exit(64);
  }
} catch (e) {
  failures.fail(`${mode}: ${e.stack ?? e}`);
}
if (failures.count > 0) {
  console.error(`${failures.count} failures`);
  process.exit(1);
}
console.log(`${mode}: all checks held`);
process.exit(0);
