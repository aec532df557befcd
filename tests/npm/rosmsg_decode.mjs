// Judges the stack's ROS 2 message definitions with Foxglove's own libraries:
//   node rosmsg_decode.mjs EXPORT_DIR SAMPLES_DIR [PACKAGE_XML]
// EXPORT_DIR/msg/*.msg (`vlrr msgs export`): each parses with @foxglove/rosmsg (ROS 2
// grammar) into the fields and constants that idl/ declares.
// SAMPLES_DIR (`vlrr msgs samples`): per type, the full definition (as rosbag2 and MCAP carry
// it), one CDR sample (the stack's wire bytes) and its values; each sample decodes with
// @foxglove/rosmsg2-serialization to exactly those values, field by field.
// PACKAGE_XML (ros2/vlrr_msgs/package.xml): its <depend>s are exactly the packages whose
// types the definitions use.
// Prints one line per type and exits 1 on any difference, naming the type and the field.
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import fs from "node:fs";
import { normalise } from "./normalise.mjs";
import path from "node:path";

const [exportDir, samplesDir, packageXml] = process.argv.slice(2);
if (!exportDir || !samplesDir) {
  console.error("usage: node rosmsg_decode.mjs EXPORT_DIR SAMPLES_DIR");
  process.exit(2);
}
const errors = [];

function compare(want, got, where) {
  if (Array.isArray(want)) {
    if (!Array.isArray(got) || got.length !== want.length) {
      errors.push(`${where}: want ${want.length} elements, got ${JSON.stringify(got)}`);
      return;
    }
    want.forEach((w, i) => compare(w, got[i], `${where}[${i}]`));
  } else if (want && typeof want === "object") {
    if (!got || typeof got !== "object") {
      errors.push(`${where}: want an object, got ${JSON.stringify(got)}`);
      return;
    }
    for (const k of Object.keys(want)) compare(want[k], got[k], `${where}.${k}`);
    for (const k of Object.keys(got)) if (!(k in want)) errors.push(`${where}.${k}: decoded but not in the sample`);
  } else if (typeof want === "number" && typeof got === "number") {
    // float32 fields come back as the nearest float32
    if (!(got === want || got === Math.fround(want))) errors.push(`${where}: want ${want}, got ${got}`);
  } else if (want !== got) {
    errors.push(`${where}: want ${JSON.stringify(want)}, got ${JSON.stringify(got)}`);
  }
}

// 1. The exported .msg files: each is the first section of its type's full definition (what
// rosidl builds is what bags carry), and that definition parses into the file's fields and
// constants (a .msg alone cannot parse: the types it uses are in the full definition).
const msgDir = path.join(exportDir, "msg");
const msgFiles = fs.readdirSync(msgDir).filter((f) => f.endsWith(".msg")).sort();
if (msgFiles.length === 0) errors.push(`${msgDir}: no .msg file`);
for (const f of msgFiles) {
  const text = fs.readFileSync(path.join(msgDir, f), "utf8");
  const defPath = path.join(samplesDir, f.replace(/\.msg$/, ".msgdef"));
  if (!fs.existsSync(defPath)) {
    errors.push(`${f}: no full definition ${defPath}`);
    continue;
  }
  const def = fs.readFileSync(defPath, "utf8");
  if (!def.startsWith(text) || !(def.length === text.length || def.slice(text.length).startsWith("=".repeat(80) + "\nMSG: ")))
    errors.push(`${f}: not the first section of ${defPath}`);
  try {
    const [root] = parse(def, { ros2: true });
    const fields = root.definitions.filter((d) => !d.isConstant);
    const constants = root.definitions.filter((d) => d.isConstant);
    const lines = text.split("\n").filter((l) => l.trim() !== "");
    if (fields.length + constants.length !== lines.length)
      errors.push(`${f}: ${lines.length} lines but ${fields.length} fields and ${constants.length} constants parsed`);
    for (const c of constants)
      if (!text.includes(`${c.name}=${c.value}\n`)) errors.push(`${f}: constant ${c.name} parsed as ${c.value}`);
    console.log(`parsed ${f}: ${fields.length} fields, ${constants.length} constants`);
  } catch (e) {
    errors.push(`${f}: @foxglove/rosmsg cannot parse it: ${e.message}`);
  }
}

// 2. One sample of every type, decoded with its full definition.
const index = JSON.parse(fs.readFileSync(path.join(samplesDir, "index.json"), "utf8"));
if (index.length !== msgFiles.length) errors.push(`${index.length} samples for ${msgFiles.length} exported types`);
for (const { type, name } of index) {
  const def = fs.readFileSync(path.join(samplesDir, `${name}.msgdef`), "utf8");
  const bytes = fs.readFileSync(path.join(samplesDir, `${name}.cdr`));
  const want = JSON.parse(fs.readFileSync(path.join(samplesDir, `${name}.json`), "utf8"));
  try {
    const reader = new MessageReader(parse(def, { ros2: true }));
    const got = normalise(reader.readMessage(new Uint8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength)));
    const before = errors.length;
    compare(want, got, type);
    console.log(`decoded ${type}: ${bytes.length} bytes, ${errors.length === before ? "every field equal" : "DIFFERS"}`);
  } catch (e) {
    errors.push(`${type}: cannot decode: ${e.message}`);
  }
}

// 3. The interface package depends on exactly the packages its types use.
if (packageXml) {
  const xml = fs.readFileSync(packageXml, "utf8");
  const declared = new Set([...xml.matchAll(/<depend>([^<]+)<\/depend>/g)].map((m) => m[1].trim()));
  const used = new Set();
  for (const { name } of index)
    for (const m of fs.readFileSync(path.join(samplesDir, `${name}.msgdef`), "utf8").matchAll(/^MSG: ([^/\n]+)\//gm))
      if (m[1] !== "vlrr_msgs") used.add(m[1]);
  const show = (s) => [...s].sort().join(", ");
  if (show(declared) !== show(used)) errors.push(`${packageXml}: <depend> ${show(declared)}; the types use ${show(used)}`);
  else console.log(`package.xml depends on exactly ${show(used)}`);
}

for (const e of errors) console.error(`FAIL ${e}`);
console.log(errors.length === 0 ? `ok: ${msgFiles.length} definitions, ${index.length} samples` : `${errors.length} failures`);
process.exit(errors.length === 0 ? 0 : 1);
