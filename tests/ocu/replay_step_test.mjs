// The command path that steps a replay from the operator station (docs/recording.md "Stepping
// from the operator station"), without the station: datagrams in the page's own format
// (ocu/web/wire.js) sent by UDP straight to `traverse replay --step --vehicle FILE`'s [operator]
// address, and the replay's terminal output read back. Forged (wrong key), unknown-key, replayed,
// not-in-control and not-writable commands are refused with their reason and run nothing; a step
// runs exactly one release, `step` 3 three, `run_to_s` every release up to that time.
//   node replay_step_test.mjs --listen HOST:PORT --key-file KEY --other-key-file KEY --log FILE
import { readFileSync } from "node:fs";
import { createHmac, randomBytes } from "node:crypto";
import { createSocket } from "node:dgram";
import { encodeCommandDatagram, parseKeyFile } from "../../ocu/web/wire.js";

const args = Object.fromEntries(
  process.argv.slice(2).reduce((pairs, a, i, all) => {
    if (a.startsWith("--")) pairs.push([a.slice(2), all[i + 1]]);
    return pairs;
  }, []),
);
const [host, port] = args.listen.split(":");
const key = parseKeyFile(readFileSync(args["key-file"], "utf8"));
const other = parseKeyFile(readFileSync(args["other-key-file"], "utf8"));
const hmac = (k, data) => new Uint8Array(createHmac("sha256", k).update(data).digest());
const socket = createSocket("udp4");
const log = (...m) => console.log("replay_step_test:", ...m);
const problems = [];

let counter = BigInt(Date.now()) * 1000n;
function datagram(command, { withKey = key, keyId = withKey.keyId } = {}) {
  counter += 1n;
  return encodeCommandDatagram(command, { keyId, counter, key: withKey.key, hmac, timestampNs: BigInt(Date.now()) * 1000000n });
}
const send = (bytes) => new Promise((resolve, reject) => socket.send(bytes, Number(port), host, (e) => (e ? reject(e) : resolve())));
const write = (operatorId, field, value, options) => datagram({ operatorId, verb: "write_buffer", channel: "replay.control", field, value }, options);

// The releases the replay has printed ("t 0.123 s: channels..."), in order, and its station lines.
function releases() {
  const text = readFileSync(args.log, "utf8");
  return [...text.matchAll(/(?:^|\] )t (\d+\.\d{3}) s:/gm)].map((m) => Number(m[1]));
}
const stationLines = () => readFileSync(args.log, "utf8").split("\n").filter((l) => l.startsWith("station: ") || l.includes("] station: ")).length;

async function until(what, fn, ms = 15000) {
  const end = Date.now() + ms;
  while (Date.now() < end) {
    const v = fn();
    if (v) return v;
    await new Promise((r) => setTimeout(r, 50));
  }
  throw new Error(`timed out waiting for ${what}`);
}

// Sends `bytes` and waits for the replay's verdict line: a refusal with `reason`, or an obeyed
// command; returns the releases printed after it settled.
async function expectRefused(what, bytes, reason) {
  const before = releases().length;
  const text = () => readFileSync(args.log, "utf8");
  const seen = text().split(`command refused (${reason})`).length;
  await send(bytes);
  await until(`${what}: refused (${reason})`, () => text().split(`command refused (${reason})`).length > seen);
  const after = releases().length;
  if (after !== before) problems.push(`${what}: ${after - before} release(s) run by a refused command`);
  else log(`${what}: refused (${reason}), nothing run`);
}

async function expectReleases(what, bytesList, count, check = () => null) {
  const before = releases();
  for (const b of bytesList) await send(b);
  const after = await until(`${what}: ${count} release(s)`, () => {
    const r = releases();
    return r.length >= before.length + count ? r : null;
  });
  // Settle: nothing more may come.
  await new Promise((r) => setTimeout(r, 600));
  const settled = releases();
  if (settled.length !== before.length + count) problems.push(`${what}: ${settled.length - before.length} releases, expected ${count}`);
  const ran = settled.slice(before.length);
  if (ran.some((t, i) => t <= (i ? ran[i - 1] : before.at(-1) ?? -1))) problems.push(`${what}: release times not increasing: ${ran}`);
  const p = check(ran, before);
  if (p) problems.push(`${what}: ${p}`);
  log(`${what}: ran ${ran.length} release(s), t ${ran.join(", ")} s`);
  return ran;
}

const A = 0x5e000001, B = 0x5e000002;
try {
  await until("the replay's first release", () => releases().length >= 1);
  await expectRefused("forged (random key)", write(A, "step", 1, { withKey: { keyId: key.keyId, key: randomBytes(32) } }), "bad_mac");
  await expectRefused("another key", write(A, "step", 1, { withKey: other }), "unknown_key");
  await expectRefused("step without control", write(A, "step", 1), "not_in_control");
  await expectReleases("take control, step 1", [datagram({ operatorId: A, verb: "take_control" }), write(A, "step", 1)], 1);
  const again = write(A, "step", 1);
  await expectReleases("step 1", [again], 1);
  await expectRefused("the same datagram again", again, "replayed");
  await expectRefused("a field not writable", write(A, "reserved", 1), "not_writable");
  await expectRefused("no such field", write(A, "faster", 1), "unknown_channel");
  await expectRefused("another operator's take control", datagram({ operatorId: B, verb: "take_control" }), "not_in_control");
  await expectRefused("another operator's step", write(B, "step", 1), "not_in_control");
  await expectReleases("step 3", [write(A, "step", 3)], 3);
  const last = releases().at(-1);
  const to = Math.round((last + 0.1) * 1000) / 1000;
  const before = releases().length;
  await send(write(A, "run_to_s", to));
  // Done when it waits again: its prompt ends the output.
  await until(`run to ${to} s`, () => releases().length > before && readFileSync(args.log, "utf8").endsWith("q: quit] "));
  await new Promise((r) => setTimeout(r, 600));
  const ran = releases().slice(before);
  if (ran.length < 2 || ran.at(-1) > to) problems.push(`run to ${to} s: ran ${ran}`);
  else log(`run to ${to} s: ran ${ran.length} releases, the last at t ${ran.at(-1)} s`);
  // Control handed back, for the page (ocu_replay_test.sh runs it next).
  await send(datagram({ operatorId: A, verb: "release_control" }));
  await until("release_control obeyed", () => readFileSync(args.log, "utf8").includes(`station: release_control (operator ${A})`));
  if (stationLines() < 12) problems.push(`the replay said ${stationLines()} station lines`);
} catch (e) {
  problems.push(String(e.message ?? e));
}
socket.close();
if (problems.length) {
  console.error("replay_step_test: FAIL\n  " + problems.join("\n  "));
  process.exit(1);
}
log("ok");
