// A recording cut short (a power cut; kill -9 keeps the page cache, so a cut anywhere is what
// to test) reads up to its last whole chunk with both readers (docs/recording.md):
//   node check_cuts.mjs FILE.mcap TRAVERSE [MAX_BYTES]
// From the file's own chunk index and message indexes (read with @mcap/core), the messages of
// each chunk; then cuts at every chunk boundary (and a byte either side) and at 60 random
// offsets within the first MAX_BYTES (default 64 MiB): @mcap/core's stream reader, fed the file
// up to each cut, yields exactly the messages of the chunks that end before it; our reader
// (`TRAVERSE record-info` on the cut file) reports the same count, exit 3 and a reason, for 8 of
// the boundary cuts and 8 of the random ones.
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import { execFileSync } from "node:child_process";
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";

const [file, traverse, maxArg] = process.argv.slice(2);
const fail = (why) => {
  console.error(`FAIL: ${why}`);
  process.exit(1);
};
const decompressHandlers = await loadDecompressHandlers();
const bytes = readFileSync(file);
const maxBytes = Math.min(bytes.length, Number(maxArg ?? 64 * 1024 * 1024));
const readable = {
  size: async () => BigInt(bytes.length),
  read: async (offset, length) => new Uint8Array(bytes.buffer, bytes.byteOffset + Number(offset), Number(length)),
};
const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.length);
// Per chunk: where it ends and how many messages its MessageIndex records list.
const chunks = [...reader.chunkIndexes]
  .sort((a, b) => Number(a.chunkStartOffset - b.chunkStartOffset))
  .map((ci) => {
    let count = 0;
    for (const offset of ci.messageIndexOffsets.values()) {
      const at = Number(offset);
      if (view.getUint8(at) !== 0x07) fail(`no MessageIndex record at ${at}`);
      count += view.getUint32(at + 9 + 2, true) / 16;
    }
    return { end: Number(ci.chunkStartOffset + ci.chunkLength), count };
  });
let total = 0;
for (const c of chunks) c.cumulative = total += c.count;
const expected = (cut) => {
  let n = 0;
  for (const c of chunks) if (c.end <= cut) n = c.cumulative;
  return n;
};

const boundary = [];
for (const c of chunks) if (c.end + 1 <= maxBytes) boundary.push(c.end - 1, c.end, c.end + 1);
let seed = 12345;
const random = Array.from({ length: 60 }, () => {
  seed = (seed * 1103515245 + 12345) % 2147483648;
  return Math.floor((seed / 2147483648) * maxBytes);
});
const cuts = [...new Set([...boundary, ...random])].sort((a, b) => a - b);

// One stream reader fed the file up to each cut in turn: what it has yielded at a cut is what a
// file cut there gives it.
const stream = new McapStreamReader({ decompressHandlers });
let fed = 0;
let streamed = 0;
for (const cut of cuts) {
  stream.append(bytes.subarray(fed, cut));
  fed = cut;
  for (let r; (r = stream.nextRecord()); ) if (r.type === "Message") ++streamed;
  if (streamed !== expected(cut)) fail(`stream reader at a cut at ${cut}: ${streamed} messages, expected ${expected(cut)}`);
}

const dir = mkdtempSync(join(tmpdir(), "traverse_cuts_"));
try {
  const pick = (list, n) => list.filter((_, i) => i % Math.max(1, Math.floor(list.length / n)) === 0).slice(0, n);
  const ours = [...pick(boundary, 8), ...pick(random, 8)];
  for (const cut of ours) {
    const path = join(dir, "cut.mcap");
    writeFileSync(path, bytes.subarray(0, cut));
    let out;
    let status = 0;
    try {
      out = execFileSync(traverse, ["record-info", path], { encoding: "utf8", stdio: ["ignore", "pipe", "pipe"] });
    } catch (e) {
      status = e.status;
      out = e.stdout;
    }
    if (cut < 8 + 9) continue;  // too short even for the header: refused as no MCAP file
    if (status !== 3) fail(`our reader at a cut at ${cut}: exit ${status}, expected 3 (cut short)`);
    const info = JSON.parse(out);
    if (info.messages !== expected(cut)) fail(`our reader at a cut at ${cut}: ${info.messages} messages, expected ${expected(cut)}`);
    if (!info.problem) fail(`our reader at a cut at ${cut}: no reason given`);
  }
  const whole = JSON.parse(execFileSync(traverse, ["record-info", file], { encoding: "utf8" }));
  if (!whole.complete || whole.messages !== total) fail(`our reader on the whole file: ${whole.messages} of ${total}`);
  console.log(`ok: ${cuts.length} cuts (${boundary.length} at chunk boundaries) read by @mcap/core's stream reader, ${ours.length} by ours, up to the last whole chunk; ${chunks.length} chunks, ${total} messages`);
} finally {
  rmSync(dir, { recursive: true, force: true });
}
