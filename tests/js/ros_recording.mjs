// A recording of the ROS side, read as Foxglove and ROS tools read a rosbag2
// MCAP file: @mcap/core's indexed reader; every channel's schema is ros2msg,
// named pkg/msg/Name, whose definitions (parsed by @foxglove/rosmsg) are the
// standard ones of @foxglove/rosmsg-msgs-common; the channel carries its
// writers' offered_qos_profiles and the ROS topic name; and every message
// decodes with the ROS 2 deserialiser (@foxglove/rosmsg2-serialization) from
// the file's own schema.
//
//   node ros_recording.mjs RECORDING.mcap [--expect /odom,/tf,...]
import { McapIndexedReader } from "@mcap/core";
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import common from "@foxglove/rosmsg-msgs-common";
import lz4 from "@foxglove/wasm-lz4";
import zstd from "@foxglove/wasm-zstd";
import { open } from "node:fs/promises";

const [file, ...rest] = process.argv.slice(2);
if (!file) {
  console.error("usage: node ros_recording.mjs RECORDING.mcap [--expect TOPICS]");
  process.exit(64);
}
const expectTopics = (rest[0] === "--expect" ? rest[1] : "/odom,/tf,/joint_states,/diagnostics,/estop,/cmd_vel").split(",");

await zstd.isLoaded;
await lz4.isLoaded;
const fh = await open(file, "r");
const size = (await fh.stat()).size;
const reader = await McapIndexedReader.Initialize({
  readable: {
    size: async () => BigInt(size),
    read: async (offset, length) => {
      const buf = new Uint8Array(Number(length));
      await fh.read(buf, 0, Number(length), Number(offset));
      return buf;
    },
  },
  decompressHandlers: {
    zstd: (buffer, n) => zstd.decompress(buffer, Number(n)),
    lz4: (buffer, n) => lz4(buffer, Number(n)),
  },
});

let failed = 0;
const fail = (what) => {
  console.log(`FAIL ${what}`);
  ++failed;
};
const standard = common.ros2jazzy;
// What @foxglove/rosmsg makes of a definition, without the names it fixes up.
const fields = (d) => JSON.stringify(d.definitions);

const decoders = new Map();
for (const [id, ch] of reader.channelsById) {
  const schema = reader.schemasById.get(ch.schemaId);
  if (!schema || schema.encoding !== "ros2msg" || ch.messageEncoding !== "cdr") {
    fail(`${ch.topic}: schema ${schema?.encoding} / messages ${ch.messageEncoding}, not ros2msg / cdr`);
    continue;
  }
  if (!ch.topic.startsWith("/")) fail(`${ch.topic}: not a ROS topic name`);
  if (!/^\w+\/msg\/\w+$/.test(schema.name)) fail(`${ch.topic}: schema name ${schema.name} is not pkg/msg/Name`);
  if (!(ch.metadata.get("offered_qos_profiles") ?? "").includes("reliability:")) fail(`${ch.topic}: no offered_qos_profiles`);
  const parsed = parse(new TextDecoder().decode(schema.data), { ros2: true });
  parsed.forEach((d, i) => {
    const name = i === 0 ? schema.name.replace("/msg/", "/") : d.name;
    if (name === "builtin_interfaces/Time") return; // the parser's builtin "time"
    if (!standard[name]) fail(`${ch.topic}: ${name} has no standard definition`);
    else if (fields(d) !== fields(standard[name])) fail(`${ch.topic}: ${name} differs from the standard definition`);
  });
  decoders.set(id, { reader: new MessageReader(parsed), topic: ch.topic, type: schema.name, n: 0, last: undefined });
}

for await (const m of reader.readMessages()) {
  const d = decoders.get(m.channelId);
  if (!d) continue;
  try {
    d.last = d.reader.readMessage(m.data);
    ++d.n;
  } catch (e) {
    fail(`${d.topic}: message ${m.sequence} does not decode: ${e.message}`);
  }
}
const byTopic = new Map([...decoders.values()].map((d) => [d.topic, d]));
for (const t of expectTopics) {
  const d = byTopic.get(t);
  if (!d || d.n === 0) fail(`${t}: no messages recorded`);
}
const odom = byTopic.get("/odom")?.last;
if (odom && (odom.header.frame_id !== "odom" || odom.child_frame_id !== "base_link")) fail("/odom: frames");
for (const d of decoders.values()) console.log(`OK ${d.topic} ${d.type}: ${d.n} messages decoded`);
await fh.close();
console.log(failed === 0 ? "ros recording: every message decoded as ROS 2" : `ros recording: ${failed} failures`);
process.exit(failed === 0 ? 0 : 1);
