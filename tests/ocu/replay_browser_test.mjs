// The operator station's page stepping a replay (docs/recording.md "Stepping from the operator
// station"): Debian's chromium, headless, driven by playwright-core, loads traverse-ocu's page
// over `traverse replay --step --vehicle FILE`. The Replay panel appears (the replay shares
// replay.state), the key is pasted, and a real click on Step makes the replay run exactly one
// release (its terminal output, --log) and the page show that release's time; a second click
// the next; "run to" runs every release up to the time typed in. Writes a screenshot.
//   node replay_browser_test.mjs --url http://127.0.0.1:PORT/ --key-file FILE --log FILE
//        [--screenshot PNG] [--seconds S]
import { readFileSync } from "node:fs";
import { launchPage, parseArgs } from "./test_lib.mjs";

const args = parseArgs();
const seconds = Number(args.seconds ?? 90);
const deadline = Date.now() + seconds * 1000;
const log = (...m) => console.log("replay_browser_test:", ...m);
const problems = [];

// The releases the replay printed, and whether it waits for the next step (its prompt ends
// the output).
const releases = () => [...readFileSync(args.log, "utf8").matchAll(/(?:^|\] )t (\d+\.\d{3}) s:/gm)].map((m) => m[1]);
const waiting = () => readFileSync(args.log, "utf8").endsWith("q: quit] ");

const { page, close } = await launchPage(problems);

async function until(what, fn, ms = 20000) {
  const end = Math.min(Date.now() + ms, deadline);
  while (Date.now() < end) {
    const v = await fn().catch(() => null);
    if (v) return v;
    await new Promise((r) => setTimeout(r, 100));
  }
  throw new Error(`timed out waiting for ${what}`);
}
const shownTime = () => page.textContent("#replay-time");

// One click; the replay must run `count` releases and wait again, and the page show the last.
async function clickAndSee(what, selector, count) {
  const before = releases();
  await page.click(selector);
  const after = await until(`${what}: the replay runs`, async () => {
    const r = releases();
    return r.length >= before.length + count && waiting() ? r : null;
  });
  await new Promise((r) => setTimeout(r, 500));
  const settled = releases();
  if (settled.length !== before.length + count) problems.push(`${what}: the replay ran ${settled.length - before.length} releases, expected ${count}`);
  const want = `t ${settled.at(-1)} s`;
  const shown = await until(`${what}: the page shows ${want}`, async () => ((await shownTime()) === want ? want : null)).catch((e) => {
    problems.push(`${e.message} (it shows ${JSON.stringify(page.textContent("#replay-time"))})`);
    return null;
  });
  log(`${what}: the replay ran ${settled.length - before.length} release(s) (${settled.slice(before.length).join(", ")} s); the page shows ${shown ?? "something else"}`);
  return settled;
}

let exitCode = 0;
try {
  await page.goto(args.url);
  await until("the Replay panel", () => page.evaluate(() => window.ocu?.replay !== null && !document.getElementById("replay").hidden));
  const first = await shownTime();
  const printed = releases();
  if (first !== `t ${printed.at(-1)} s`) problems.push(`the page shows ${first}, the replay is at t ${printed.at(-1)} s`);
  if (!(await page.isDisabled("#replay-step"))) problems.push("Step is enabled without a key");
  await page.fill("#key-text", readFileSync(args["key-file"], "utf8"));
  await page.click("#key-use");
  await until("the key in the page", () => page.evaluate(() => window.ocu.key && window.ocu.connected && window.ocu.replay));
  await until("Step enabled", async () => !(await page.isDisabled("#replay-step")));
  await clickAndSee("first Step (takes control too)", "#replay-step", 1);
  const holder = await page.evaluate(() => window.ocu.replay.holder_id === window.ocu.operatorId);
  if (!holder) problems.push("the replay's state does not show this page in control");
  await clickAndSee("second Step", "#replay-step", 1);
  const at = Number(releases().at(-1));
  const to = (at + 0.1).toFixed(3);
  await page.fill("#replay-to", to);
  const before = releases().length;
  await page.click("#replay-run-to");
  await until(`run to ${to}`, async () => (releases().length > before + 1 && waiting() ? true : null));
  await new Promise((r) => setTimeout(r, 500));
  const last = releases().at(-1);
  if (Number(last) > Number(to)) problems.push(`run to ${to}: ran past it, to ${last}`);
  await until(`the page shows t ${last} s`, async () => ((await shownTime()) === `t ${last} s` ? true : null));
  log(`run to ${to} s: ${releases().length - before} releases, the page shows t ${last} s`);
  const info = await page.textContent("#replay-info");
  if (!/commands obeyed/.test(info) || !/control: this page/.test(info)) problems.push(`the panel says ${info}`);
  if (args.screenshot) await page.screenshot({ path: args.screenshot });
} catch (e) {
  problems.push(String(e.message ?? e));
}
await close();
if (problems.length) {
  console.error("replay_browser_test: FAIL\n  " + problems.join("\n  "));
  exitCode = 1;
} else {
  log("ok");
}
process.exit(exitCode);
