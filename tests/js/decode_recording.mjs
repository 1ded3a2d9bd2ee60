// Reads a logger recording with the libraries Foxglove Studio itself uses —
// @mcap/core (indexed and streaming readers), @foxglove/omgidl-parser and
// @foxglove/omgidl-serialization for the stack's own types, @foxglove/rosmsg
// and @foxglove/rosmsg2-serialization (the ROS 2 deserialiser) for ROS types
// recorded with ros2msg schemas, @foxglove/wasm-zstd / wasm-lz4 — and checks
// every message of every channel against the values the publisher wrote.
//
//   node decode_recording.mjs RECORDING.mcap EXPECTED.jsonl [--min-per-channel N]
//
// EXPECTED.jsonl (tests/integration/logger_traffic.cpp): one line per sample
// published, {"topic", "type", "seq", "value"}, every number as a string. A
// message of the stack's own types is matched to what was published by its
// header.seq; a ROS type has none (seq null), so its message is matched to
// one published value on its topic that it equals, each value used once.
// Exit 0 when everything decodes to the expected values, 1 otherwise.
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { parse as parseRosMsg } from "@foxglove/rosmsg";
import { MessageReader as Ros2MessageReader } from "@foxglove/rosmsg2-serialization";
import lz4 from "@foxglove/wasm-lz4";
import zstd from "@foxglove/wasm-zstd";
import { open, readFile } from "node:fs/promises";

import { compare, Failures, readExpected, takeByValue } from "./expected_values.mjs";

const [file, expectedPath, ...rest] = process.argv.slice(2);
if (!file || !expectedPath) {
  console.error("usage: node decode_recording.mjs RECORDING.mcap EXPECTED.jsonl [--min-per-channel N]");
  process.exit(64);
}
const minPerChannel = rest[0] === "--min-per-channel" ? Number(rest[1]) : 1;

await zstd.isLoaded;
await lz4.isLoaded;
const decompressHandlers = {
  zstd: (buffer, size) => zstd.decompress(buffer, Number(size)),
  lz4: (buffer, size) => lz4(buffer, Number(size)),
};

const expected = await readExpected(expectedPath);
const failures = new Failures();
const fail = (what) => failures.fail(what);

const fh = await open(file, "r");
const size = (await fh.stat()).size;
const readable = {
  size: async () => BigInt(size),
  read: async (offset, length) => {
    const buf = new Uint8Array(Number(length));
    await fh.read(buf, 0, Number(length), Number(offset));
    return buf;
  },
};
const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
if (reader.chunkIndexes.length === 0) fail("the file has no chunk indexes");

const decoders = new Map();  // channel id -> { reader, defs, schemaName }
for (const [id, channel] of reader.channelsById) {
  const schema = reader.schemasById.get(channel.schemaId);
  if (!schema) {
    fail(`channel ${id} (${channel.topic}) has no schema`);
    continue;
  }
  if (!["omgidl", "ros2msg"].includes(schema.encoding) || channel.messageEncoding !== "cdr") {
    fail(`channel ${channel.topic}: schema ${schema.encoding}, messages ${channel.messageEncoding}`);
    continue;
  }
  const text = new TextDecoder().decode(schema.data);
  if (schema.encoding === "ros2msg") {
    // As Foxglove reads a rosbag2 file: the first definition is the type's own.
    const parsed = parseRosMsg(text, { ros2: true });
    const defs = new Map(parsed.map((d, i) => [i === 0 ? schema.name : d.name, d]));
    if (!channel.metadata.get("offered_qos_profiles")) fail(`channel ${channel.topic}: no offered_qos_profiles`);
    decoders.set(id, { reader: new Ros2MessageReader(parsed), defs, schemaName: schema.name, ros: true });
    continue;
  }
  const parsed = parseIDL(text);
  const defs = new Map(parsed.map((d) => [d.name, d]));
  decoders.set(id, { reader: new MessageReader(schema.name, parsed), defs, schemaName: schema.name });
}

const perChannel = new Map();
let total = 0;
for await (const m of reader.readMessages()) {
  const d = decoders.get(m.channelId);
  if (!d) continue;
  const topic = reader.channelsById.get(m.channelId).topic;
  const value = d.reader.readMessage(m.data);
  let key, e;
  if (d.ros) {
    key = `${topic}@${m.logTime}`;
    e = takeByValue(expected, topic, value, d.defs, d.schemaName);
    if (!e) {
      fail(`${key}: recorded ${JSON.stringify(value, (k, v) => (typeof v === "bigint" ? v.toString() : v)).slice(0, 300)}, which was never published there`);
      continue;
    }
  } else {
    key = `${topic}#${value.header.seq.toString()}`;
    e = expected.bySeq.get(key);
    if (!e) {
      fail(`${key}: recorded but never published`);
      continue;
    }
  }
  if (e.type !== d.schemaName) fail(`${topic}: schema ${d.schemaName}, published as ${e.type}`);
  compare(failures, key, e.value, value, d.defs, d.schemaName);
  perChannel.set(topic, (perChannel.get(topic) ?? 0) + 1);
  ++total;
}

// The statistics record agrees with what was read.
const stats = reader.statistics;
if (!stats || stats.messageCount !== BigInt(total)) {
  fail(`statistics say ${stats?.messageCount} messages, ${total} read`);
}
for (const [id, channel] of reader.channelsById) {
  const n = perChannel.get(channel.topic) ?? 0;
  if (n < minPerChannel) fail(`${channel.topic}: ${n} messages decoded, at least ${minPerChannel} expected`);
  console.log(`OK ${channel.topic} ${n} messages (${decoders.get(id)?.schemaName})`);
}

// The streaming reader (what `mcap cat` and Studio's streaming path use) sees the same.
const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
stream.append(await readFile(file));
let streamed = 0;
for (let rec; (rec = stream.nextRecord()); ) if (rec.type === "Message") ++streamed;
if (!stream.done()) fail("streaming reader did not reach the footer");
if (streamed !== total) fail(`streaming reader read ${streamed} messages, indexed reader ${total}`);

await fh.close();
if (failures.count > 0) {
  console.error(`${failures.count} mismatches`);
  process.exit(1);
}
console.log(`decoded ${total} messages on ${decoders.size} channels: every value as published`);
