// Slow clients beside a normal one, all real FoxgloveClients over `ws`
// (tests/integration/bridge_stack_test.cpp runs it):
//   stalled  subscribes to every channel, then reads nothing at all;
//   trickle  subscribes to every channel, then reads 10 kB/s;
//   normal   subscribes to WheelState and EStop and reads everything.
// For S seconds it prints once a second a line
//   normal wheel_state=N estop=M estop_latency_max_ms=X stalled=B trickle=B
// and at the end one JSON line `result {...}` with the normal client's
// WheelState count, every EStop's latency (receive time against its
// header stamp, same machine) and the bytes each slow client read, all
// counted from the `measuring` line on.
//
//   node bridge_slow.mjs URL --seconds S
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
// CommonJS whose named exports Node cannot see statically: taken from the default export.
import wsProtocol from "@foxglove/ws-protocol";
import { WebSocket } from "ws";

const { FoxgloveClient } = wsProtocol;

const [url, ...rest] = process.argv.slice(2);
const seconds = Number(rest[rest.indexOf("--seconds") + 1] ?? 20);
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function open(name) {
  const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const s = { name, ws, client, channels: new Map(), read: 0 };
  s.ready = new Promise((resolve, reject) => {
    client.on("serverInfo", resolve);
    client.on("error", (e) => reject(new Error(`${name}: ${e?.message ?? e}`)));
  });
  client.on("advertise", (list) => {
    for (const c of list) s.channels.set(c.id, c);
  });
  client.on("close", () => {
    s.closed = true;
  });
  // What it read, counted per WebSocket message (its payload).
  ws.on("message", (data) => {
    const n = data.length ?? data.byteLength ?? 0;
    s.read += n;
    s.onData?.(n);
  });
  return s;
}

async function main() {
  const normal = open("normal"), stalled = open("stalled"), trickle = open("trickle");
  await Promise.all([normal.ready, stalled.ready, trickle.ready]);
  console.log("connected");
  await sleep(1500); // advertisements

  // The slow ones take everything there is.
  for (const s of [stalled, trickle]) for (const id of s.channels.keys()) s.client.subscribe(id);
  console.log(`slow clients subscribed to ${stalled.channels.size} channels`);
  await sleep(200);
  stalled.ws.pause();
  // 10 kB/s: a token bucket filled every 100 ms; reading stops while it is empty.
  let tokens = 1000;
  trickle.onData = (n) => {
    tokens -= n;
    if (tokens <= 0) trickle.ws.pause();
  };
  const refill = setInterval(() => {
    tokens = Math.min(tokens + 1000, 1000);
    if (tokens > 0) trickle.ws.resume();
  }, 100);

  const subs = new Map();
  for (const [id, c] of normal.channels) {
    if (c.topic === "chassis/wheel_state" || c.topic === "chassis/estop") {
      subs.set(normal.client.subscribe(id), { topic: c.topic, reader: new MessageReader(c.schemaName, parseIDL(c.schema)) });
    }
  }
  let wheel = 0;
  const estopLatencies = [];
  let started = false;
  normal.client.on("message", ({ subscriptionId, data }) => {
    const sub = subs.get(subscriptionId);
    if (!sub || !started) return;
    if (sub.topic === "chassis/wheel_state") {
      ++wheel;
    } else {
      const e = sub.reader.readMessage(data);
      const now = BigInt(Date.now()) * 1000000n;
      // Samples the bridge holds for late subscribers are older: count what was published since.
      if (e.header.source.startsWith("bridge_stack_test")) estopLatencies.push(Number(now - e.header.stamp_ns) / 1e6);
    }
  });
  await sleep(500);
  started = true;
  const read0 = { stalled: stalled.read, trickle: trickle.read };
  console.log("measuring");
  for (let t = 0; t < seconds; ++t) {
    await sleep(1000);
    const max = estopLatencies.length ? Math.max(...estopLatencies).toFixed(1) : "-";
    console.log(`normal wheel_state=${wheel} estop=${estopLatencies.length} estop_latency_max_ms=${max} ` +
                `stalled=${stalled.read - read0.stalled} trickle=${trickle.read - read0.trickle}`);
    if (normal.closed) break;
  }
  clearInterval(refill);
  console.log("result " + JSON.stringify({
    seconds, wheel_state: wheel, estop_latencies_ms: estopLatencies, stalled_read: stalled.read - read0.stalled,
    trickle_read: trickle.read - read0.trickle, normal_closed: !!normal.closed,
  }));
  for (const s of [normal, stalled, trickle]) s.ws.terminate();
  process.exit(0);
}

main().catch((e) => {
  console.error(e.stack ?? e);
  process.exit(1);
});
