// A real browser against a real operator station (issue 27 item 5): Debian's chromium, headless,
// driven by playwright-core, loads traverse-ocu's page during a hardware-in-the-loop run and uses
// it as an operator would: the key pasted into the page, control taken, a goal typed in, the
// mission started, the e-stop pressed. Asserts: the map canvas is not blank; every node of the hierarchy is listed
// with a status colour; the goal set from the page moves the vehicle toward it; the e-stop brings
// the commanded wheel speeds to zero within --estop-cycles comms cycles, counted on the vehicle's
// own telemetry (the stamps of operator.link and vehicle.status, never the wall clock). Writes
// the page's screenshot.
//   node browser_test.mjs --url http://127.0.0.1:PORT/ --key-file FILE --screenshot PNG
//        [--seconds S] [--goal-east M --goal-north M] [--estop-cycles N]
import { readFileSync, mkdirSync } from "node:fs";
import { dirname } from "node:path";
import { launchPage, parseArgs } from "./test_lib.mjs";

const args = parseArgs();
const seconds = Number(args.seconds ?? 90);
// The goal, relative to the vehicle when control is taken: away from the course's own goal (20 m
// east), so driving toward it is the page's doing. Smoke's world is clear there.
const goalEast = Number(args["goal-east"] ?? 8);
const goalNorth = Number(args["goal-north"] ?? -12);
// Contract section 3: the e-stop zeroes the wheels within 2 of BG0 comms' 20 ms cycles (the
// operator link node runs just before comms, in its rate group).
const estopCycles = Number(args["estop-cycles"] ?? 2);
const COMMS_PERIOD_NS = 20_000_000;

const problems = [];
const log = (...m) => console.log("browser_test:", ...m);
const deadline = Date.now() + seconds * 1000;
const { page, close } = await launchPage(problems);
page.on("console", (m) => m.type() === "error" && log("console error:", m.text()));

async function until(what, fn, ms = 30000, arg = null) {
  const end = Math.min(Date.now() + ms, deadline);
  while (Date.now() < end) {
    const v = await (typeof fn === "string" ? page.evaluate(fn) : page.evaluate(fn, arg)).catch(() => null);
    if (v) return v;
    await page.waitForTimeout(200);
  }
  throw new Error(`timed out waiting for ${what}`);
}

let exitCode = 0;
try {
  await page.goto(args.url);
  await until("the station's channels", () => window.ocu?.connected && window.ocu.topics.size > 0);
  // The operator pastes the key file into the page.
  await page.fill("#key-text", readFileSync(args["key-file"], "utf8"));
  await page.click("#key-use");
  await until("the key in the page", () => window.ocu.key && window.ocu.connected && window.ocu.topics.size > 0);
  // A live vehicle shares no replay.state: the page shows no step controls.
  if (await page.isVisible("#replay")) problems.push("the Replay panel is shown beside a live vehicle");

  // The hierarchy: every node with a status channel listed with a status colour; grey ("no
  // status") only for a node that never wrote one (SP2 is off as shipped), coloured by state
  // for every other.
  const hierarchy = () => {
    const expected = [...window.ocu.topics.values()].filter((c) => c.schemaName === "NodeStatus").map((c) => c.topic.slice(10, -7));
    const listed = [...document.querySelectorAll("#hierarchy [data-node]")].map((e) => ({ node: e.dataset.node, colour: e.dataset.colour, css: getComputedStyle(e).borderLeftColor }));
    const byName = new Map(listed.map((l) => [l.node, l]));
    const reported = expected.filter((n) => window.ocu.latest.has(`/traverse/${n}.status`));
    const allListed = expected.length > 0 && expected.every((n) => byName.has(n) && byName.get(n).css !== "");
    const colouredByState = reported.every((n) => byName.get(n)?.colour !== "grey");
    return { expected, listed, reported, ok: allListed && colouredByState && reported.length >= expected.length - 1 };
  };
  const nodes = await until("every node's status", `(() => { const h = (${hierarchy})(); return h.ok ? h : null; })()`, 40000).catch(async (e) => {
    problems.push(`${e.message}: ${JSON.stringify(await page.evaluate(`(${hierarchy})()`))}`);
    return null;
  });
  if (nodes) log(`hierarchy: ${nodes.listed.map((l) => `${l.node}=${l.colour}`).join(" ")} (${nodes.reported.length} of ${nodes.expected.length} nodes reporting)`);

  // Control, then a goal typed into the page.
  await page.click("#take-control");
  await until("control held", () => window.ocu.holding, 15000);
  const start = await until("a global pose", () => {
    const g = window.ocu.latest.get("/traverse/pose.global")?.value;
    return g?.valid ? { e: g.easting_m, n: g.northing_m, stamp: Number(window.ocu.latest.get("/traverse/pose.global").stamp) } : null;
  });
  const goal = { e: start.e + goalEast, n: start.n + goalNorth };
  await page.fill("#goal-easting", goal.e.toFixed(2));
  await page.fill("#goal-northing", goal.n.toFixed(2));
  await page.click("#set-goal");
  // The vehicle waits for an operator's start (hil.sh --no-start), as on the robot.
  await page.click("#start");
  // The planner plans to the page's goal: the plan's goal (local frame) is at it in UTM. (The
  // link's last_verb cannot show it: the page's heartbeat may follow within one of its cycles.)
  const planned = await until("a plan to the page's goal", (g) => {
    const w = window.ocu.latest.get("/traverse/waypoints")?.value;
    const t = window.ocu.utmFromLocal;
    if (!w || !t || w.count === 0) return null;
    const c = Math.cos(t.yaw), s = Math.sin(t.yaw);
    const e = t.x + c * w.goal_x_m - s * w.goal_y_m, n = t.y + s * w.goal_x_m + c * w.goal_y_m;
    const off = Math.hypot(e - g.e, n - g.n);
    return off < 2 ? { off, waypoints: w.count } : null;
  }, 20000, goal).catch((e) => (problems.push(e.message), null));
  if (planned) log(`plan: ${planned.waypoints} waypoints to within ${planned.off.toFixed(2)} m of the page's goal`);
  // Started: the nodes the mission runs turn from done (blue) to executing (green).
  const running = await until("the hierarchy executing", `(() => { const h = (${hierarchy})(); return h.ok && h.listed.filter((l) => l.colour === "green").length >= 5 ? h : null; })()`, 20000).catch((e) => (problems.push(e.message), null));
  if (running) log(`hierarchy after start: ${running.listed.map((l) => `${l.node}=${l.colour}`).join(" ")}`);
  // A plot of the left wheel's commanded speed, chosen as an operator would.
  await page.selectOption("#plot-channel", "/traverse/vehicle.status");
  await until("the plot's fields", () => [...document.querySelectorAll("#plot-field option")].some((o) => o.value === "commanded_left_mps"), 10000);
  await page.selectOption("#plot-field", "commanded_left_mps");
  // The map: WM1's fused layer drawn, not one flat colour.
  const map = await until("a drawn map", () => {
    const c = document.getElementById("map");
    const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    const colours = new Set();
    let lit = 0;
    for (let i = 0; i < d.length; i += 4 * 7) {
      colours.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
      if (d[i] + d[i + 1] + d[i + 2] > 30) lit++;
    }
    return window.ocu.grids.size > 0 && colours.size >= 3 && lit > 100 ? { colours: colours.size, lit } : null;
  });
  log(`map: ${map.colours} colours, ${map.lit} lit samples`);
  // A click on the map fills the goal fields with that point in UTM (the operator's other way to
  // give a goal): WM1's map is 40 m across, centred on the vehicle.
  await page.click("#map", { position: { x: 300, y: 120 } });
  const clicked = await page.evaluate(() => [Number(document.getElementById("goal-easting").value), Number(document.getElementById("goal-northing").value)]);
  const fromVehicle = Math.hypot(clicked[0] - start.e, clicked[1] - start.n);
  if (!(fromVehicle > 1 && fromVehicle < 40)) problems.push(`a click on the map gave ${clicked}, ${fromVehicle.toFixed(1)} m from the vehicle`);

  const d0 = Math.hypot(goal.e - start.e, goal.n - start.n);
  // Toward it: 3 m closer on the vehicle's own clock, within 40 s of it.
  const moved = await until("the vehicle moving toward the page's goal", (g) => {
    const h = window.ocu.history.get("/traverse/pose.global") ?? [];
    const last = h[h.length - 1];
    if (!last) return null;
    const d = Math.hypot(g.e - last.value.easting_m, g.n - last.value.northing_m);
    return d < g.d0 - 3 ? { d, stamp: Number(last.stamp) } : null;
  }, 60000, { ...goal, d0 }).catch((e) => (problems.push(e.message), null));
  if (moved) log(`goal: ${d0.toFixed(1)} m away when set, ${moved.d.toFixed(1)} m now`);

  // The other controls, each judged by the vehicle and shown back by the page.
  const link = (field, value) => `(() => window.ocu.latest.get("/traverse/operator.link")?.value?.${field} === ${value})()`;
  await page.selectOption("#behaviour", "1");
  await page.click("#set-behaviour");
  await until("the behaviour override", link("behaviour_override", 1), 10000).catch((e) => problems.push(e.message));
  await page.selectOption("#behaviour", "-1");
  await page.click("#set-behaviour");
  await until("the behaviour back to automatic", link("behaviour_override", -1), 10000).catch((e) => problems.push(e.message));
  // No channel is writable as shipped (sim.toml [operator] writable = []): refused, and the
  // page's refusal table shows it.
  await page.fill("#write-channel", "follower.status");
  await page.fill("#write-field", "heartbeat");
  await page.fill("#write-value", "1");
  await page.click("#write-buffer");
  await until("the write refused as not writable", () => Number(document.querySelector('#link-refusals [data-reason="not_writable"] td.num')?.textContent ?? 0) > 0, 10000).catch((e) => problems.push(e.message));
  await page.click("#pause");
  await until("paused", link("paused", 1), 10000).catch((e) => problems.push(e.message));
  await page.click("#resume");
  await until("resumed", link("paused", 0), 10000).catch((e) => problems.push(e.message));
  await until("the wheels driven again", () => {
    const s = window.ocu.latest.get("/traverse/vehicle.status")?.value;
    return s && Math.abs(s.commanded_left_mps) + Math.abs(s.commanded_right_mps) > 0.1;
  }, 10000).catch((e) => problems.push(e.message));
  const plotted = await page.evaluate(() => window.ocu.plot.points.length);
  if (plotted < 5) problems.push(`the plot has ${plotted} points`);
  mkdirSync(dirname(args.screenshot), { recursive: true });
  await page.screenshot({ path: args.screenshot, fullPage: true });
  log(`screenshot: ${args.screenshot}`);

  // The e-stop, from the header button.
  await page.click("#estop");
  const count = await until("the e-stop reaching the wheels", (period) => {
    const link = window.ocu.history.get("/traverse/operator.link") ?? [];
    const engaged = link.find((m) => m.value.estop);
    if (!engaged) return null;
    const t0 = BigInt(engaged.value.stamp_ns ?? engaged.stamp);
    const all = window.ocu.history.get("/traverse/vehicle.status") ?? [];
    const before = all.filter((m) => BigInt(m.value.stamp_ns) < t0).pop();
    const status = all.filter((m) => BigInt(m.value.stamp_ns) >= t0);
    const zero = status.findIndex((m) => m.value.commanded_left_mps === 0 && m.value.commanded_right_mps === 0);
    if (zero < 0) return null;
    const after = status.slice(zero);
    return {
      cycles: Math.round(Number(BigInt(status[zero].value.stamp_ns) - t0) / period),
      statuses: zero,
      heldZero: after.every((m) => m.value.commanded_left_mps === 0 && m.value.commanded_right_mps === 0),
      seen: after.length,
      movingBefore: before ? Math.abs(before.value.commanded_left_mps) + Math.abs(before.value.commanded_right_mps) : 0,
    };
  }, 15000, COMMS_PERIOD_NS);
  log(`e-stop: commanded wheel speeds zero ${count.cycles} comms cycle(s) after the link engaged it (${count.statuses} status messages between)`);
  if (count.cycles > estopCycles) problems.push(`e-stop took ${count.cycles} comms cycles, more than ${estopCycles}`);
  if (!count.heldZero) problems.push("the wheels were commanded again after the e-stop");
  // Zero from the start would prove nothing: the wheels were being driven when it was pressed.
  if (!(count.movingBefore > 0.05)) problems.push(`the vehicle was not driving when the e-stop was pressed (${count.movingBefore} m/s)`);
  // The run ends: the supervisor's stop, as an operator would at the end of a test.
  await page.click("#stop");
  await page.waitForTimeout(500);
} catch (e) {
  problems.push(e.message);
} finally {
  await close();
}
if (problems.length) {
  console.log("FAIL:\n  " + problems.join("\n  "));
  exitCode = 1;
} else {
  console.log("ok");
}
process.exit(exitCode);
