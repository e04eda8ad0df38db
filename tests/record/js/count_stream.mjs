// What @mcap/core's stream reader reads from a recording from the front (a cut or killed file
// included), as JSON: {"messages": N, "done": true when it reached the footer}.
//   node count_stream.mjs FILE.mcap
import { McapStreamReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import { readFileSync } from "node:fs";

const stream = new McapStreamReader({ decompressHandlers: await loadDecompressHandlers() });
stream.append(readFileSync(process.argv[2]));
let messages = 0;
for (let r; (r = stream.nextRecord()); ) if (r.type === "Message") ++messages;
console.log(JSON.stringify({ messages, done: stream.done() }));
