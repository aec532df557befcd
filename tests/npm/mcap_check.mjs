// Judges an MCAP bag the stack wrote (`vlrr bag record --storage mcap`, `vlrr bag convert`)
// with the official MCAP reader and Foxglove's own decoders:
//   node mcap_check.mjs BAG_DIR INFO_JSON OUT_JSON
// For every .mcap file of BAG_DIR:
//  - @mcap/core's McapIndexedReader opens it from its footer and summary (it checks the
//    summary CRC); the header's profile is ros2; each channel has a ros2msg schema whose data
//    @foxglove/rosmsg parses (ROS 2 grammar), and cdr messages;
//  - the Data End record's CRC equals the CRC-32 of every byte before it (@foxglove/crc);
//  - readMessages() (every chunk CRC checked) yields messages in log-time order, and
//    McapStreamReader, reading the file linearly record by record, finds the same messages;
//  - the Statistics record's per-channel counts equal what was read;
//  - a Metadata record "rosbag2" holds the bag's serialized metadata;
//  - every message decodes with its schema (@foxglove/rosmsg2-serialization).
// The per-topic counts over all files must equal INFO_JSON (`vlrr bag info --json`).
// OUT_JSON: per topic, the count and the first and last decoded message, for the caller to
// compare with what was published. Exits 1 on any difference, naming file, topic and check.
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { crc32 } from "@foxglove/crc";
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import * as zstd from "@foxglove/wasm-zstd";
import lz4 from "@foxglove/wasm-lz4";
import fs from "node:fs";
import { normalise } from "./normalise.mjs";
import path from "node:path";

const [bagDir, infoJson, outJson] = process.argv.slice(2);
if (!bagDir || !infoJson || !outJson) {
  console.error("usage: node mcap_check.mjs BAG_DIR INFO_JSON OUT_JSON");
  process.exit(2);
}
await zstd.isLoaded;
await lz4.isLoaded;
const decompressHandlers = {
  zstd: (buffer, size) => zstd.decompress(buffer, Number(size)),
  lz4: (buffer, size) => lz4(buffer, Number(size)),
};
const errors = [];

const counts = {};
const out = {};
const files = fs.readdirSync(bagDir).filter((f) => f.endsWith(".mcap")).sort();
if (files.length === 0) errors.push(`${bagDir}: no .mcap file`);

for (const name of files) {
  const file = path.join(bagDir, name);
  const bytes = new Uint8Array(fs.readFileSync(file));
  const readable = {
    size: async () => BigInt(bytes.byteLength),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  let reader;
  try {
    reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  } catch (e) {
    errors.push(`${name}: @mcap/core refuses the file: ${e.message}`);
    continue;
  }
  if (reader.header.profile !== "ros2") errors.push(`${name}: profile '${reader.header.profile}', want ros2`);
  if (reader.chunkIndexes.length === 0 && (reader.statistics?.messageCount ?? 0n) > 0n)
    errors.push(`${name}: messages but no chunk index`);
  // The data section's CRC: every byte from the file's start to the Data End record.
  if (reader.dataSectionCrc === undefined) {
    errors.push(`${name}: the Data End record carries no CRC`);
  } else {
    const got = crc32(bytes.subarray(0, Number(reader.dataEndOffset)));
    if (got !== reader.dataSectionCrc) errors.push(`${name}: data section CRC ${got}, Data End says ${reader.dataSectionCrc}`);
  }
  const decoders = new Map();
  for (const [id, ch] of reader.channelsById) {
    const schema = reader.schemasById.get(ch.schemaId);
    if (!schema) {
      errors.push(`${name}: channel ${ch.topic} has no schema`);
      continue;
    }
    if (schema.encoding !== "ros2msg") errors.push(`${name}: schema ${schema.name} encoding '${schema.encoding}'`);
    if (ch.messageEncoding !== "cdr") errors.push(`${name}: channel ${ch.topic} message encoding '${ch.messageEncoding}'`);
    if (!ch.metadata.get("offered_qos_profiles")) errors.push(`${name}: channel ${ch.topic} has no offered_qos_profiles`);
    try {
      const text = new TextDecoder().decode(schema.data);
      decoders.set(id, new MessageReader(parse(text, { ros2: true })));
    } catch (e) {
      errors.push(`${name}: schema ${schema.name} of ${ch.topic} does not parse: ${e.message}`);
    }
  }
  const perChannel = new Map();
  let last = -1n;
  let indexed = 0;
  try {
    for await (const m of reader.readMessages({ validateCrcs: true })) {
      ++indexed;
      if (m.logTime < last) errors.push(`${name}: message ${indexed} out of log-time order`);
      last = m.logTime;
      perChannel.set(m.channelId, (perChannel.get(m.channelId) ?? 0) + 1);
      const topic = reader.channelsById.get(m.channelId)?.topic ?? `channel ${m.channelId}`;
      counts[topic] = (counts[topic] ?? 0) + 1;
      const dec = decoders.get(m.channelId);
      if (!dec) continue;
      let value;
      try {
        value = normalise(dec.readMessage(m.data));
      } catch (e) {
        errors.push(`${name}: ${topic} message at ${m.logTime} does not decode: ${e.message}`);
        continue;
      }
      const o = (out[topic] ??= { count: 0, first: value, last: value });
      o.count += 1;
      o.last = value;
    }
  } catch (e) {
    errors.push(`${name}: readMessages: ${e.message}`);
  }
  for (const [id, n] of reader.statistics?.channelMessageCounts ?? new Map()) {
    if ((perChannel.get(id) ?? 0) !== Number(n))
      errors.push(`${name}: Statistics says ${n} messages on channel ${id}, read ${perChannel.get(id) ?? 0}`);
  }
  let rosbag2 = 0;
  for await (const md of reader.readMetadata({ name: "rosbag2" })) {
    if (!md.metadata.get("serialized_metadata")?.includes("rosbag2_bagfile_information"))
      errors.push(`${name}: metadata rosbag2 has no serialized_metadata`);
    ++rosbag2;
  }
  if (rosbag2 !== 1) errors.push(`${name}: ${rosbag2} rosbag2 metadata records, want 1`);
  // The same file read linearly: every record in order, chunks decompressed, CRCs checked.
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(bytes);
  let streamed = 0;
  try {
    for (let r; (r = stream.nextRecord()); ) if (r.type === "Message") ++streamed;
    if (!stream.done()) errors.push(`${name}: the stream reader did not reach the end`);
  } catch (e) {
    errors.push(`${name}: McapStreamReader: ${e.message}`);
  }
  if (streamed !== indexed) errors.push(`${name}: ${streamed} messages read linearly, ${indexed} through the index`);
  console.log(`${name}: ${indexed} messages, ${reader.chunkIndexes.length} chunks, ${reader.channelsById.size} channels`);
}

const info = JSON.parse(fs.readFileSync(infoJson, "utf8"));
for (const t of info.topics) {
  if ((counts[t.name] ?? 0) !== t.message_count)
    errors.push(`${t.name}: vlrr bag info says ${t.message_count}, @mcap/core read ${counts[t.name] ?? 0}`);
}
fs.writeFileSync(outJson, JSON.stringify(out, null, 1));
if (errors.length) {
  for (const e of errors) console.error(e);
  process.exit(1);
}
console.log(`ok: ${Object.values(counts).reduce((a, b) => a + b, 0)} messages on ${Object.keys(counts).length} topics`);
