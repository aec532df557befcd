// Watches the stack through vlrr-foxglove-bridge with Foxglove's own client
// (@foxglove/ws-protocol over the ws package), as Foxglove or Lichtblick would:
//   node foxglove_check.mjs --url ws://127.0.0.1:PORT --out OUT_JSON
//        [--topics /a,/b] [--stall] [--max-seconds S] [--connect-seconds S]
// It retries the connection until the bridge is up, checks serverInfo (no capabilities: the
// bridge cannot be used to command) and each advertised channel (cdr, a ros2msg schema that
// @foxglove/rosmsg parses), subscribes to the topics named (all with --stall), and until the
// bridge closes the connection (the mission is over) or S seconds pass:
//  - normally decodes every Message Data frame with its channel's schema
//    (@foxglove/rosmsg2-serialization) and keeps per topic the count, the rate from the
//    frames' receive stamps, and the first and last values; odometry and the simulator's truth
//    are paired by their header stamps and compared;
//  - with --stall subscribes to everything and then stops reading its socket, a client that
//    hangs: the bridge must not let it slow the stack.
// OUT_JSON: {server, channels, topics: {name: {count, rate_hz, first, last}}, odom_vs_truth:
// {pairs, max_m, median_m}, errors}. Exits 1 when anything failed to parse or decode.
import wsProtocol from "@foxglove/ws-protocol";
const { FoxgloveClient } = wsProtocol;
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import WebSocket from "ws";
import fs from "node:fs";
import { normalise } from "./normalise.mjs";

const args = process.argv.slice(2);
const opt = (name, fallback) => {
  const i = args.indexOf(name);
  return i >= 0 && i + 1 < args.length ? args[i + 1] : fallback;
};
const url = opt("--url");
const outPath = opt("--out");
const wanted = new Set((opt("--topics", "") || "").split(",").filter((t) => t));
const stall = args.includes("--stall");
const maxSeconds = Number(opt("--max-seconds", "60"));
const connectSeconds = Number(opt("--connect-seconds", "30"));
if (!url || !outPath) {
  console.error("usage: node foxglove_check.mjs --url ws://HOST:PORT --out OUT_JSON [--topics a,b] [--stall]");
  process.exit(2);
}

const errors = [];
const result = { server: null, channels: [], topics: {}, odom_vs_truth: null, errors };
const decoders = new Map(); // subscription id -> {topic, reader}
const subscribed = new Set(); // channel ids
const odom = [];
const truth = [];

function stampNs(v) {
  const s = v?.header?.stamp;
  return s ? BigInt(s.sec) * 1000000000n + BigInt(s.nanosec) : null;
}

function attach(client, ws) {
  client.on("serverInfo", (info) => {
    result.server = { name: info.name, capabilities: info.capabilities };
    if ((info.capabilities ?? []).length !== 0) errors.push(`the bridge offers capabilities ${info.capabilities}`);
  });
  client.on("status", (s) => errors.push(`status from the bridge: ${s.message}`));
  client.on("advertise", (channels) => {
    for (const ch of channels) {
      result.channels.push(ch.topic);
      if (ch.encoding !== "cdr") errors.push(`${ch.topic}: encoding ${ch.encoding}`);
      if (ch.schemaEncoding !== "ros2msg") errors.push(`${ch.topic}: schemaEncoding ${ch.schemaEncoding}`);
      let reader;
      try {
        reader = new MessageReader(parse(ch.schema, { ros2: true }));
      } catch (e) {
        errors.push(`${ch.topic}: schema ${ch.schemaName} does not parse: ${e.message}`);
        continue;
      }
      if ((stall || wanted.has(ch.topic)) && !subscribed.has(ch.id)) {
        subscribed.add(ch.id);
        const sub = client.subscribe(ch.id);
        decoders.set(sub, { topic: ch.topic, reader });
      }
    }
    // A hanging client: subscribed, then it never reads again.
    if (stall && subscribed.size > 0 && !ws._socket.isPaused()) setTimeout(() => ws._socket.pause(), 100);
  });
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    const d = decoders.get(subscriptionId);
    if (!d) {
      errors.push(`a frame for unknown subscription ${subscriptionId}`);
      return;
    }
    let value;
    try {
      value = normalise(d.reader.readMessage(new Uint8Array(data.buffer, data.byteOffset, data.byteLength)));
    } catch (e) {
      errors.push(`${d.topic}: a frame does not decode: ${e.message}`);
      return;
    }
    const t = (result.topics[d.topic] ??= { count: 0, first_ns: timestamp.toString(), first: value });
    t.count += 1;
    t.last_ns = timestamp.toString();
    t.last = value;
    if (d.topic === "/vlrr/odom" || d.topic === "/vlrr/sim/truth") {
      const p = value.pose?.pose?.position;
      const s = stampNs(value);
      if (p && s !== null) (d.topic === "/vlrr/odom" ? odom : truth).push([s, p.x, p.y, p.z]);
    }
  });
}

function connect(deadline) {
  return new Promise((resolve) => {
    const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
    const client = new FoxgloveClient({ ws });
    attach(client, ws); // before the open: serverInfo and the first advertise follow at once
    let opened = false;
    client.on("open", () => {
      opened = true;
      resolve({ ws, client });
    });
    client.on("error", () => {
      if (opened) return;
      ws.terminate();
      if (Date.now() > deadline) resolve(null);
      else setTimeout(() => connect(deadline).then(resolve), 200);
    });
  });
}

const conn = await connect(Date.now() + connectSeconds * 1000);
if (!conn) {
  errors.push(`could not connect to ${url} within ${connectSeconds} s`);
  fs.writeFileSync(outPath, JSON.stringify(result, null, 1));
  process.exit(1);
}
const { ws, client } = conn;

await new Promise((resolve) => {
  client.on("close", resolve);
  setTimeout(resolve, maxSeconds * 1000);
});
try {
  ws.terminate();
} catch {}

for (const t of Object.values(result.topics)) {
  const span = Number(BigInt(t.last_ns) - BigInt(t.first_ns)) / 1e9;
  t.rate_hz = t.count > 1 && span > 0 ? (t.count - 1) / span : 0;
}
// Odometry against the simulator's truth at the same stamp (the nearest within 10 ms).
if (odom.length && truth.length) {
  truth.sort((a, b) => (a[0] < b[0] ? -1 : 1));
  const errs = [];
  let j = 0;
  for (const [s, x, y, z] of odom) {
    while (j + 1 < truth.length && truth[j + 1][0] <= s) ++j;
    let best = null;
    for (const k of [j, j + 1]) {
      if (k >= truth.length) continue;
      const dt = truth[k][0] > s ? truth[k][0] - s : s - truth[k][0];
      if (dt <= 10000000n && (best === null || dt < best.dt)) best = { dt, k };
    }
    if (!best) continue;
    const [, tx, ty, tz] = truth[best.k];
    errs.push(Math.hypot(x - tx, y - ty, z - tz));
  }
  errs.sort((a, b) => a - b);
  result.odom_vs_truth = {
    pairs: errs.length,
    max_m: errs.length ? errs[errs.length - 1] : null,
    median_m: errs.length ? errs[Math.floor(errs.length / 2)] : null,
  };
}
fs.writeFileSync(outPath, JSON.stringify(result, null, 1));
for (const e of errors) console.error(e);
console.log(
  Object.entries(result.topics)
    .map(([k, v]) => `${k}: ${v.count} (${v.rate_hz.toFixed(1)} Hz)`)
    .join(", ") || "no messages",
);
process.exit(errors.length ? 1 : 0);
