// A real Foxglove client against a real traverse-ocu (issue 27 item 5): @foxglove/ws-protocol's
// FoxgloveClient over `ws` connects, receives the advertised channels, subscribes to every one,
// and decodes at least one message of each with its advertised JSON Schema (tests/ocu/
// schema_check.mjs). A topic whose source channel the vehicle never wrote (per /ocu/channels:
// generation 0) cannot have a message and is listed, not failed. It also checks the read-only
// parameters and, with --forged N, publishes N operator commands that must not be obeyed: with
// --expect-link the vehicle's /traverse/operator.link must count every one as refused (bad MAC),
// with --datagrams-file the stand-in vehicle must have received every one unchanged.
//   node foxglove_client_test.mjs --url ws://127.0.0.1:PORT [--seconds S] [--forged N]
//        [--expect-link] [--datagrams-file FILE] [--key-file FILE]
import { readFileSync, existsSync } from "node:fs";
import { createHmac, randomBytes } from "node:crypto";
import { createRequire } from "node:module";
import { checkSchema } from "./schema_check.mjs";
import { encodeCommandDatagram, parseKeyFile } from "../../ocu/web/wire.js";

const require = createRequire(new URL("../../ocu/package.json", import.meta.url));
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");

const args = Object.fromEntries(
  process.argv.slice(2).reduce((pairs, a, i, all) => {
    if (a.startsWith("--")) pairs.push([a.slice(2), all[i + 1] && !all[i + 1].startsWith("--") ? all[i + 1] : "true"]);
    return pairs;
  }, []),
);
const url = args.url;
const seconds = Number(args.seconds ?? 40);
const forged = Number(args.forged ?? 0);
if (!url) {
  console.error("usage: foxglove_client_test.mjs --url ws://HOST:PORT ...");
  process.exit(2);
}

// OperatorRefusal's names (firmware_like/msg/operator_messages.hpp), which index refused[].
const REFUSALS = ["none", "malformed", "not_authenticated", "unknown_key", "bad_mac", "replayed", "wrong_type", "bad_verb", "not_in_control", "out_of_range", "unknown_channel", "not_writable"];

const problems = [];
const channels = new Map(); // id -> {topic, schema, schemaName}
const received = new Map(); // topic -> {count, bad}
let channelTable = null;
let statuses = [];
let parameters = null;
let link = null; // latest /traverse/operator.link value
let firstLink = null;
const stats = { nullNumbers: 0 };
const decoder = new TextDecoder();

// The channel a topic is made from (ocu/station.cpp build_topics), for "never written".
function sourceOf(topic) {
  if (topic.startsWith("/traverse/")) return topic.slice("/traverse/".length);
  if (topic === "/camera/left") return "sp1_left.image";
  if (topic === "/camera/right") return "sp1_right.image";
  if (topic === "/wm1/confidence" || topic === "/wm1/elevation") return "wm1.surface";
  if (topic === "/wm2/confidence" || topic === "/wm2/elevation") return "wm2.surface";
  if (topic.startsWith("/wm1/")) return "wm1.layers";
  if (topic.startsWith("/wm2/")) return "wm2.layers";
  if (topic === "/plan") return "waypoints";
  if (["/pose", "/tf", "/driven_path"].includes(topic)) return "pose.local";
  return null;
}

const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
let serverInfo = null;
client.on("serverInfo", (info) => (serverInfo = info));
client.on("status", (s) => statuses.push(s));
client.on("error", (e) => problems.push(`socket error: ${e.message ?? e}`));
client.on("parameterValues", (p) => {
  if (p.id === "all") parameters = p.parameters;
});
client.on("advertise", (list) => {
  for (const c of list) {
    let schema = null;
    try {
      schema = JSON.parse(c.schema);
    } catch (e) {
      problems.push(`${c.topic}: advertised schema is not JSON: ${e.message}`);
    }
    if (c.encoding !== "json" || c.schemaEncoding !== "jsonschema") problems.push(`${c.topic}: encoding ${c.encoding}/${c.schemaEncoding}`);
    channels.set(c.id, { topic: c.topic, schema, schemaName: c.schemaName });
    received.set(c.topic, { count: 0, bad: 0 });
    client.subscribe(c.id);
  }
});
const subscriptionTopic = new Map();
const originalSubscribe = client.subscribe.bind(client);
client.subscribe = (channelId) => {
  const id = originalSubscribe(channelId);
  subscriptionTopic.set(id, channels.get(channelId));
  return id;
};
client.on("message", ({ subscriptionId, data }) => {
  const channel = subscriptionTopic.get(subscriptionId);
  if (!channel) return problems.push(`message for unknown subscription ${subscriptionId}`);
  const r = received.get(channel.topic);
  let value;
  try {
    value = JSON.parse(decoder.decode(data));
  } catch (e) {
    r.bad++;
    if (r.bad === 1) problems.push(`${channel.topic}: not JSON: ${e.message}`);
    return;
  }
  const found = channel.schema ? checkSchema(value, channel.schema, channel.topic, stats) : [];
  if (found.length > 0) {
    r.bad++;
    if (r.bad === 1) problems.push(...found.slice(0, 5));
  } else {
    r.count++;
  }
  if (channel.topic === "/ocu/channels") channelTable = value.channels;
  if (channel.topic === "/traverse/operator.link") {
    link = value;
    firstLink ??= value;
  }
});

function sleep(ms) {
  return new Promise((resolve) => setTimeout(resolve, ms));
}

function unwritten() {
  const g = new Map((channelTable ?? []).map((c) => [c.name, c]));
  return [...received.keys()].filter((topic) => {
    const src = sourceOf(topic);
    // Attached and never written: nothing to decode. Not attached is a failure, not an excuse.
    return src && g.has(src) && g.get(src).attached && g.get(src).generation === 0;
  });
}

function pending() {
  const excused = new Set(unwritten());
  return [...received.entries()].filter(([topic, r]) => r.count === 0 && !excused.has(topic)).map(([t]) => t);
}

const deadline = Date.now() + seconds * 1000;
while (channels.size === 0 && Date.now() < deadline) await sleep(100);
if (channels.size === 0) {
  console.log("FAIL: no channel advertised");
  process.exit(1);
}
if (!serverInfo?.capabilities?.includes("clientPublish") || !serverInfo.supportedEncodings?.includes("traverse.wire")) {
  problems.push(`serverInfo lacks clientPublish/traverse.wire: ${JSON.stringify(serverInfo)}`);
}
client.getParameters([], "all");
// A second viewer at the same time: the station logs it (so /log has news) and serves both.
const second = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
let secondAdvertised = 0;
second.on("advertise", (list) => (secondAdvertised += list.length));
await sleep(1500);
second.close();

while (Date.now() < deadline && (pending().length > 0 || channelTable === null)) await sleep(250);
console.log(`every channel decoded or excused after ${((Date.now() - (deadline - seconds * 1000)) / 1000).toFixed(1)} s${pending().length ? ` (still pending: ${pending().slice(0, 5).join(" ")})` : ""}`);

// Parameters: the controller's config, read-only.
if (!parameters || parameters.length < 10) problems.push(`getParameters gave ${parameters?.length ?? 0} values`);
else if (!parameters.some((p) => p.name.startsWith("/supervisor/"))) problems.push("no /supervisor/ parameter");
const before = statuses.length;
client.setParameters([{ name: parameters?.[0]?.name ?? "/x", value: 1 }], "set");
await sleep(500);
if (!statuses.slice(before).some((s) => s.level === 2 && /read-only/.test(s.message))) problems.push("setParameters was not refused as read-only");
if (secondAdvertised !== channels.size) problems.push(`the second client saw ${secondAdvertised} channels, not ${channels.size}`);

// Bad commands through the station: with the vehicle's key at hand (--key-file), a third each of
// forged (a wrong key's MAC), malformed (another wire version, or cut short: refused before the
// MAC is looked at) and replayed (a command already obeyed, byte for byte), between two good
// commands in the page's format that must be obeyed; without it, forged ones only. Sent at 500 a
// second, within what the vehicle's link takes (16 a 20 ms cycle): a faster flood is dropped by
// the kernel's socket buffer, uncounted, which is what a flood should get.
if (forged > 0) {
  const commandChannel = client.advertise({ topic: "/traverse/operator_command", encoding: "traverse.wire", schemaName: "traverse.OperatorDatagram" });
  const realKey = args["key-file"] && existsSync(args["key-file"]) ? parseKeyFile(readFileSync(args["key-file"], "utf8")) : null;
  const keyId = realKey?.keyId ?? 1;
  const hmac = (key, data) => new Uint8Array(createHmac("sha256", key).update(data).digest());
  const me = 0x5eed0002;
  await sleep(300);
  const base = firstLink ?? link;
  let counter = BigInt(Date.now()) * 1000n;
  if (base?.last_counter !== undefined && BigInt(base.last_counter) >= counter) counter = BigInt(base.last_counter) + 1n;
  const good = (verb) => encodeCommandDatagram({ operatorId: me, verb }, { keyId, counter: counter++, key: realKey.key, hmac });
  const expectLink = args["expect-link"] === "true";
  let obeyed = null;
  if (realKey && expectLink) {
    obeyed = good("take_control");
    client.sendMessage(commandChannel, obeyed);
    await sleep(500);
  }
  const sent = { bad_mac: 0, malformed: 0, replayed: 0 };
  for (let i = 0; i < forged; i++) {
    const kind = !obeyed ? "bad_mac" : ["bad_mac", "malformed", "replayed"][i % 3];
    let datagram;
    if (kind === "bad_mac") {
      datagram = encodeCommandDatagram({ operatorId: 0x5eed0001, verb: i % 2 === 0 ? "estop" : "take_control" }, { keyId, counter: counter + BigInt(i), key: randomBytes(32), hmac });
    } else if (kind === "malformed") {
      datagram = encodeCommandDatagram({ operatorId: me, verb: "estop" }, { keyId, counter: counter + BigInt(i), key: realKey.key, hmac });
      if (i % 2 === 0) datagram[4] = 2; // wire version 2
      else datagram = datagram.subarray(0, datagram.length - 1 - (i % 40)); // the trailer cut short
    } else {
      datagram = obeyed;
    }
    sent[kind]++;
    client.sendMessage(commandChannel, datagram);
    if (i % 10 === 9) await sleep(20);
  }
  counter += BigInt(forged);
  // After the flood (during it the kernel may drop one), the holder's heartbeats, as the page
  // sends them, so control is not lost to the lease (control_lease_s) however long the vehicle
  // takes to count the flood on a loaded machine.
  let heartbeats = 0;
  const heartbeat = () => {
    client.sendMessage(commandChannel, good("heartbeat"));
    heartbeats++;
  };
  let beating = null;
  if (obeyed) {
    heartbeat();
    beating = setInterval(heartbeat, 2000);
  }
  await sleep(2500);
  if (args["datagrams-file"]) {
    const sizes = existsSync(args["datagrams-file"]) ? readFileSync(args["datagrams-file"], "utf8").trim().split("\n").filter(Boolean) : [];
    if (sizes.length !== forged) problems.push(`the vehicle received ${sizes.length} datagrams, not ${forged}`);
    else if (!sizes.every((s) => Number(s) === 36 + 120 + 44)) problems.push(`datagram sizes changed on the way: ${[...new Set(sizes)].join(",")}`);
  }
  if (expectLink) {
    const refusedOf = (l, why) => l?.refused?.[REFUSALS.indexOf(why)] ?? null;
    const counted = (why) => (refusedOf(link, why) ?? 0) - (refusedOf(base, why) ?? 0);
    const deadlineLink = Date.now() + 8000;
    while (Date.now() < deadlineLink && Object.entries(sent).some(([why, n]) => counted(why) < n)) await sleep(200);
    if (refusedOf(link, "bad_mac") === null) problems.push(`/traverse/operator.link has no refusal counts: ${JSON.stringify(link)?.slice(0, 300)}`);
    for (const [why, n] of Object.entries(sent)) if (counted(why) !== n) problems.push(`operator.link counted ${counted(why)} ${why}, not ${n}`);
    if (beating) clearInterval(beating);
    // Every good command sent (take_control, the heartbeats) counted before the figures are read:
    // the link is read at the station's rate, later on a loaded machine.
    const goodSent = (obeyed ? 1 : 0) + heartbeats;
    const accepted = () => (link?.accepted ?? 0) - (base?.accepted ?? 0);
    const settle = Date.now() + 10000;
    while (Date.now() < settle && accepted() < goodSent) await sleep(100);
    await sleep(300);
    // More accepted than the good ones sent is a bad one obeyed; fewer is a good one refused
    // (control lost), which the release below then shows.
    const acceptedBad = Math.max(0, accepted() - goodSent);
    if (acceptedBad !== 0) problems.push(`operator.link accepted ${acceptedBad} bad commands`);
    if (link?.estop) problems.push("a bad e-stop was obeyed");
    console.log(`operator.link: ${Object.entries(sent).map(([why, n]) => `${counted(why)}/${n} ${why}`).join(", ")} refused; ${acceptedBad} bad ones obeyed`);
    if (obeyed) {
      const before = link?.accepted ?? 0;
      client.sendMessage(commandChannel, good("release_control"));
      const deadlineOk = Date.now() + 10000;
      while (Date.now() < deadlineOk && (link?.accepted ?? 0) === before) await sleep(100);
      if ((link?.accepted ?? 0) !== before + 1) problems.push(`release_control with the real key was not obeyed after the bad commands (accepted ${before} -> ${link?.accepted}; link ${JSON.stringify(link)?.slice(0, 400)})`);
      else console.log("operator.link: the good commands around them obeyed (take_control, release_control)");
    }
  }
}

client.close();
const excused = unwritten();
const missing = pending();
for (const topic of missing) problems.push(`${topic}: no message decoded in ${seconds} s`);
const detached = (channelTable ?? []).filter((c) => !c.attached);
// Shared only by a replay (`traverse replay --share`, docs/ocu.md): a live vehicle's station neither
// advertises nor lists it.
if (received.has("/traverse/replay.state")) problems.push("/traverse/replay.state advertised for a live vehicle");
if ((channelTable ?? []).some((c) => c.name === "replay.state")) problems.push("replay.state listed in /ocu/channels for a live vehicle");
if (detached.length) problems.push(`${detached.length} channel(s) never attached: ${detached.map((c) => `${c.name} (${c.error})`).slice(0, 5).join(", ")}`);
const decoded = [...received.values()].filter((r) => r.count > 0).length;
console.log(`${channels.size} channels advertised, ${decoded} decoded with their schemas, ${excused.length} never written by the vehicle${excused.length ? ": " + excused.join(" ") : ""}; ${stats.nullNumbers} NaN/inf numbers as null`);
if (problems.length > 0) {
  console.log("FAIL:\n  " + problems.join("\n  "));
  process.exit(1);
}
console.log("ok");
process.exit(0);
