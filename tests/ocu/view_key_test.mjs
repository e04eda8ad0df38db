// A station started with --view-needs-key (ocu/server.cpp): a viewer without the key's token is
// told why and gets no channel; with a wrong token the same; with the token made from the key
// (ocu/web/wire.js viewToken, as the page makes it) it gets every channel.
//   node view_key_test.mjs --url ws://127.0.0.1:PORT --key-file FILE
import { readFileSync } from "node:fs";
import { createHmac } from "node:crypto";
import { createRequire } from "node:module";
import { parseKeyFile, viewToken } from "../../ocu/web/wire.js";

const require = createRequire(new URL("../../ocu/package.json", import.meta.url));
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");
const args = Object.fromEntries(process.argv.slice(2).reduce((p, a, i, all) => (a.startsWith("--") && p.push([a.slice(2), all[i + 1]]), p), []));
const hmac = (key, data) => new Uint8Array(createHmac("sha256", key).update(data).digest());
const key = parseKeyFile(readFileSync(args["key-file"], "utf8"));

function visit(url) {
  return new Promise((resolve) => {
    const seen = { channels: 0, statuses: [], closed: false, capabilities: null };
    const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
    client.on("serverInfo", (i) => (seen.capabilities = i.capabilities));
    client.on("advertise", (list) => (seen.channels += list.length));
    client.on("status", (s) => seen.statuses.push(s));
    client.on("close", () => (seen.closed = true));
    client.on("error", () => {});
    setTimeout(() => (client.close(), resolve(seen)), 1500);
  });
}

const problems = [];
for (const [name, query] of [["no token", ""], ["a wrong token", "?view=" + "0".repeat(64)]]) {
  const v = await visit(args.url + "/" + query);
  if (v.channels !== 0) problems.push(`${name}: ${v.channels} channels advertised`);
  if (!v.statuses.some((s) => s.level === 2 && /needs the operator key/.test(s.message))) problems.push(`${name}: not told why`);
  if (!v.closed) problems.push(`${name}: the connection stayed open`);
  if (v.capabilities?.length) problems.push(`${name}: capabilities offered: ${v.capabilities}`);
}
const ok = await visit(`${args.url}/?view=${viewToken(key.key, hmac)}`);
if (ok.channels < 10) problems.push(`with the key's token: ${ok.channels} channels`);
if (problems.length) {
  console.log("FAIL:\n  " + problems.join("\n  "));
  process.exit(1);
}
console.log(`ok: refused without the key's token, ${ok.channels} channels with it`);
