// Reads recordings with Foxglove's @mcap/core (a reader no one here wrote; docs/recording.md):
//   node check_recording.mjs [--pairs WxH] COUNTS.json FILE.mcap [FILE.mcap...]
// COUNTS.json is the recorder's own account (`traverse run --record` writes it). Checks, over the
// files together: every recorded channel is listed with a schema of encoding traverse.struct;
// each channel's message count equals the recorder's count and the file's statistics; per
// channel the log times never decrease and the sequence (the channel's generation) increases;
// every message decodes with its schema's text, a stamp_ns field is never after the log time,
// and a NodeStatus on NAME.status names NAME. Prints one line per file and exits 1 on the first
// failure.
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import { readFileSync } from "node:fs";
import { parseSchema, decode } from "./traverse_struct.mjs";

// --pairs WxH: SP1's raw camera pairs (sp1_*.pair, CameraPair) must be there, every pair SP1
// grabbed (pair_number 1, 2, ... without a gap), each W x H, its two images filling exactly the
// message's used bytes, neither image blank.
const args = process.argv.slice(2);
let pairs = null;
if (args[0] === "--pairs") {
  const [w, h] = args[1].split("x").map(Number);
  pairs = { width: w, height: h };
  args.splice(0, 2);
}
const [countsFile, ...files] = args;
if (!countsFile || files.length === 0) {
  console.error("usage: node check_recording.mjs [--pairs WxH] COUNTS.json FILE.mcap [FILE.mcap...]");
  process.exit(2);
}
const fail = (why) => {
  console.error(`FAIL: ${why}`);
  process.exit(1);
};
const decompressHandlers = await loadDecompressHandlers();
const counts = JSON.parse(readFileSync(countsFile, "utf8"));
const seen = new Map();  // topic -> { count, lastLogTime, lastSequence }

for (const file of files) {
  const bytes = readFileSync(file);
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, length) => new Uint8Array(bytes.buffer, bytes.byteOffset + Number(offset), Number(length)),
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const schemas = new Map();
  for (const [id, s] of reader.schemasById) {
    if (s.encoding !== "traverse.struct") fail(`${file}: schema ${s.name} has encoding ${s.encoding}`);
    schemas.set(id, parseSchema(new TextDecoder().decode(s.data)));
  }
  const topics = new Map();
  for (const [id, c] of reader.channelsById) {
    if (c.schemaId === 0 || !schemas.has(c.schemaId)) fail(`${file}: channel ${c.topic} has no schema`);
    if (c.messageEncoding !== "traverse.struct") fail(`${file}: channel ${c.topic} encoding ${c.messageEncoding}`);
    topics.set(id, c.topic);
  }
  for (const c of counts.channels)
    if (![...topics.values()].includes(c.topic)) fail(`${file}: channel ${c.topic} is not listed`);
  const inFile = new Map();
  let messages = 0;
  for await (const m of reader.readMessages()) {
    ++messages;
    const topic = topics.get(m.channelId);
    const schema = schemas.get(reader.channelsById.get(m.channelId).schemaId);
    let s = seen.get(topic);
    if (!s) seen.set(topic, (s = { count: 0, lastLogTime: -1n, lastSequence: -1, pairs: 0 }));
    if (m.logTime < s.lastLogTime) fail(`${topic}: log time ${m.logTime} after ${s.lastLogTime}`);
    if (m.sequence <= s.lastSequence) fail(`${topic}: sequence ${m.sequence} after ${s.lastSequence}`);
    s.lastLogTime = m.logTime;
    s.lastSequence = m.sequence;
    ++s.count;
    inFile.set(m.channelId, (inFile.get(m.channelId) ?? 0n) + 1n);
    let value;
    try {
      value = decode(schema, m.data);
    } catch (e) {
      fail(`${topic}: message ${m.sequence} does not decode: ${e.message}`);
    }
    if (typeof value.stamp_ns === "bigint" && value.stamp_ns > BigInt(m.logTime))
      fail(`${topic}: stamp_ns ${value.stamp_ns} after the log time ${m.logTime}`);
    if (schema.root.name === "NodeStatus" && topic.endsWith(".status") && value.name !== topic.slice(0, -7))
      fail(`${topic}: the status names "${value.name}"`);
    if (pairs && schema.root.name === "CameraPair") {
      const number = Number(value.pair_number);
      if (number !== (s.lastPair ?? 0) + 1) fail(`${topic}: pair ${number} after ${s.lastPair ?? 0}`);
      s.lastPair = number;
      if (value.dropped === 0) {
        if (value.width !== pairs.width || value.height !== pairs.height)
          fail(`${topic}: a ${value.width} x ${value.height} pair, expected ${pairs.width} x ${pairs.height}`);
        const image = value.width * value.height * value.channels;
        if (m.data.length > 40 + 2 * image) fail(`${topic}: ${m.data.length} bytes for two ${image}-byte images`);
        const left = value.pixels.subarray(0, image), right = value.pixels.subarray(image, 2 * image);
        if (!left.some((b) => b !== 0) || !right.some((b) => b !== 0)) fail(`${topic}: pair ${number} has a blank image`);
        ++s.pairs;
      }
    }
  }
  const stats = reader.statistics;
  if (!stats || stats.messageCount !== BigInt(messages)) fail(`${file}: statistics count ${stats?.messageCount}, read ${messages}`);
  for (const [id, n] of stats.channelMessageCounts)
    if (inFile.get(id) !== n) fail(`${file}: statistics give ${topics.get(id)} ${n} messages, read ${inFile.get(id)}`);
  // The stream reader (what reads a cut file) gives the same messages from the front.
  const stream = new McapStreamReader({ decompressHandlers });
  stream.append(bytes);
  let streamed = 0;
  for (let r; (r = stream.nextRecord()); ) if (r.type === "Message") ++streamed;
  if (!stream.done()) fail(`${file}: the stream reader did not reach the end`);
  if (streamed !== messages) fail(`${file}: stream reader ${streamed} messages, indexed ${messages}`);
  console.log(`${file}: ${messages} messages on ${topics.size} channels, ${reader.chunkIndexes.length} chunks, read by @mcap/core`);
}
for (const c of counts.channels) {
  const got = seen.get(c.topic)?.count ?? 0;
  if (got !== c.recorded) fail(`${c.topic}: ${got} messages in the files, the recorder counted ${c.recorded}`);
}
if (pairs) {
  for (const topic of ["sp1_left.pair", "sp1_right.pair"]) {
    const n = seen.get(topic)?.pairs ?? 0;
    if (n === 0) fail(`${topic}: no camera pair recorded`);
    console.log(`${topic}: ${n} pairs of ${pairs.width} x ${pairs.height}, every one SP1 grabbed`);
  }
}
const total = counts.channels.reduce((n, c) => n + c.recorded, 0);
console.log(`ok: ${counts.channels.length} channels, ${total} messages, counts equal the recorder's`);
