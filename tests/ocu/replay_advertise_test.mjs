// A replay's own channel through the station (docs/ocu.md, docs/recording.md): @foxglove/ws-protocol's
// client sees /traverse/replay.state advertised while `traverse replay --share` runs, decodes one
// message of it, and sees it unadvertised once the replay has ended (its segment gone), so a live
// vehicle's station never shows a replay's channel. Prints "advertised" when it has the message;
// the caller then ends the replay.
//   node replay_advertise_test.mjs --url ws://HOST:PORT [--seconds S]
import { parseArgs, require } from "./test_lib.mjs";

const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");

const args = parseArgs();
const TOPIC = "/traverse/replay.state";
const seconds = Number(args.seconds ?? 30);
let channelId = null;
let messages = 0;
let unadvertised = false;

const client = new FoxgloveClient({ ws: new WebSocket(args.url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
client.on("advertise", (list) => {
  for (const c of list) {
    if (c.topic !== TOPIC) continue;
    if (channelId !== null) {
      console.log(`FAIL: ${TOPIC} advertised twice (ids ${channelId}, ${c.id})`);
      process.exit(1);
    }
    channelId = c.id;
    client.subscribe(c.id);
  }
});
client.on("message", ({ data }) => {
  const value = JSON.parse(new TextDecoder().decode(data));
  if (typeof value.releases !== "number") {
    console.log(`FAIL: ${TOPIC} message without releases: ${JSON.stringify(value).slice(0, 200)}`);
    process.exit(1);
  }
  if (++messages === 1) console.log("advertised");
});
client.on("unadvertise", (ids) => {
  if (ids.includes(channelId)) unadvertised = true;
});

const start = Date.now();
while (Date.now() - start < seconds * 1000 && !unadvertised) await new Promise((r) => setTimeout(r, 100));
client.close();
if (channelId === null || messages === 0) {
  console.log(`FAIL: ${TOPIC} ${channelId === null ? "never advertised" : "advertised but no message"} in ${seconds} s`);
  process.exit(1);
}
if (!unadvertised) {
  console.log(`FAIL: ${TOPIC} still advertised ${seconds} s after the replay was asked to end`);
  process.exit(1);
}
console.log(`replay_advertise: ${TOPIC} advertised, ${messages} message(s), unadvertised when the replay ended`);
