// The operator station's page (docs/ocu.md; paper section 6: cameras, every map layer by source,
// the planned path, the hierarchy coloured by status, any channel's fields and plots, controls).
// It is a Foxglove WebSocket client of traverse-ocu, like Foxglove itself: it subscribes to the
// topics it shows and publishes authenticated command datagrams (wire.js) on
// /traverse/operator_command. The key stays in this tab's sessionStorage; the MAC is computed here
// with @noble/hashes, served by traverse-ocu from ocu/node_modules (plain http has no WebCrypto).
import { hmac } from "/vendor/noble-hashes/esm/hmac.js";
import { sha256 } from "/vendor/noble-hashes/esm/sha2.js";
import * as wire from "./wire.js";

const $ = (id) => document.getElementById(id);
const hmacSha256 = (key, data) => hmac(sha256, key, data);
const COMMAND_TOPIC = "/traverse/operator_command";
const COMMAND_CHANNEL = 1; // our client channel id
// The RCS hierarchy as the paper draws it (DESIGN.md section 1): who commands whom.
const TREE = [
  ["supervisor", [
    ["planner", [["follower", [["comms", []]]]]],
    ["wm2", []], ["sp2", []],
    ["wm1", []], ["pose", []], ["sp1_left", []], ["sp1_right", []], ["spc", []],
  ]],
];
const STATES = ["done", "exec", "error"];
const HEALTH = ["not connected", "ok", "late", "dead", "error"];
// OperatorRefusal, in the contract's order (docs/security.md has the vehicle's table).
const VERBS = ["none", "take_control", "release_control", "heartbeat", "start", "set_goal", "pause", "resume", "stop", "estop", "release_estop", "behaviour_override", "write_buffer"];
const REFUSALS = ["none", "malformed", "not_authenticated", "unknown_key", "bad_mac", "replayed", "wrong_type", "bad_verb", "not_in_control", "out_of_range", "unknown_channel", "not_writable"];

// A stepped replay's place (firmware_like/record/replay_control.hpp ReplayState) and the buffer
// the page writes to step it (ReplayControl), both judged by the replay's own gate.
const REPLAY_TOPIC = "/traverse/replay.state";
const REPLAY_CONTROL = "replay.control";
const REPLAY_MODES = ["running", "waiting for a step", "finished"];

// Topics whose every message the page keeps for a while (the e-stop's cycle count, plots).
const HISTORY = new Set(["/traverse/vehicle.status", "/traverse/operator.link", "/traverse/pose.global"]);
const HISTORY_LENGTH = 6000; // two minutes of 50 Hz vehicle status

// Everything the page knows, also for the tests (window.ocu).
const state = {
  connected: false,
  serverInfo: null,
  topics: new Map(), // topic -> advertised channel
  byId: new Map(), // channel id -> channel
  subs: new Map(), // subscription id -> topic
  subByTopic: new Map(),
  latest: new Map(), // topic -> {value, text, stamp}
  counts: new Map(), // topic -> messages received
  history: new Map(), // topic -> [{value, stamp}], HISTORY topics only
  statuses: [],
  events: [],
  grids: new Map(),
  plan: null,
  driven: null,
  pose: null,
  utmFromLocal: null, // {x, y, yaw}: utm = R(yaw) * local + (x, y)
  goal: null, // {easting, northing}: the goal last sent
  picked: null, // {easting, northing}: a point clicked on the map, not sent yet
  key: null,
  operatorId: 0,
  vehicleLastCounter: 0n,
  holding: false,
  commandsSent: 0,
  plot: { topic: "", field: "", points: [] },
  map: { level: "wm1", layer: "fused" },
  replay: null, // the latest replay.state: set only when attached to a stepped replay
};
window.ocu = state;
let ws = null;
let nextSubscriptionId = 1;

// ------------------------------------------------------------------------------------------------
// Key and session
function loadKey() {
  const text = sessionStorage.getItem("traverse.key");
  if (!text) return null;
  try {
    return wire.parseKeyFile(text);
  } catch {
    return null;
  }
}

function useKey(text) {
  const key = wire.parseKeyFile(text); // throws on a bad file: nothing is kept
  sessionStorage.setItem("traverse.key", text);
  state.key = key;
  showKey();
  reconnect(); // a station that needs the key for viewing lets us in now
}

function showKey() {
  $("key-state").textContent = state.key ? `key ${state.key.keyId} loaded (this tab only): commands enabled` : "no key: viewing only";
  for (const b of document.querySelectorAll("#controls button")) if (b.id !== "key-use" && b.id !== "key-forget") b.disabled = !state.key;
  $("estop").disabled = !state.key;
}

function operatorId() {
  let id = Number(sessionStorage.getItem("traverse.operator_id"));
  if (!id) {
    id = (crypto.getRandomValues(new Uint32Array(1))[0] || 1) >>> 0;
    sessionStorage.setItem("traverse.operator_id", String(id));
  }
  return id;
}

// ------------------------------------------------------------------------------------------------
// The Foxglove connection
function connect() {
  let url = `ws://${location.host}/`;
  if (state.key) url += `?view=${wire.viewToken(state.key.key, hmacSha256)}`;
  ws = new WebSocket(url, ["foxglove.websocket.v1"]);
  ws.binaryType = "arraybuffer";
  ws.onopen = () => setConnection(true);
  ws.onclose = () => {
    setConnection(false);
    setTimeout(() => { if (!ws || ws.readyState === WebSocket.CLOSED) connect(); }, 2000);
  };
  ws.onmessage = (e) => (typeof e.data === "string" ? onText(e.data) : onBinary(e.data));
}

function reconnect() {
  if (ws) {
    ws.onclose = null;
    ws.close();
  }
  resetTopics();
  connect();
}

function resetTopics() {
  state.topics.clear();
  state.byId.clear();
  state.subs.clear();
  state.subByTopic.clear();
}

function setConnection(up) {
  state.connected = up;
  const badge = $("connection");
  badge.textContent = up ? "connected" : "disconnected";
  badge.className = "badge " + (up ? "ok" : "bad");
  if (!up) resetTopics();
}

function sendJson(message) {
  if (ws && ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(message));
}

function subscribe(topic) {
  const channel = state.topics.get(topic);
  if (!channel || state.subByTopic.has(topic)) return;
  const id = nextSubscriptionId++;
  state.subs.set(id, topic);
  state.subByTopic.set(topic, id);
  sendJson({ op: "subscribe", subscriptions: [{ id, channelId: channel.id }] });
}

function unsubscribe(topic) {
  const id = state.subByTopic.get(topic);
  if (id === undefined) return;
  state.subByTopic.delete(topic);
  state.subs.delete(id);
  sendJson({ op: "unsubscribe", subscriptionIds: [id] });
}

function onText(text) {
  const m = JSON.parse(text);
  switch (m.op) {
    case "serverInfo":
      state.serverInfo = m;
      $("vehicle-name").textContent = m.metadata?.vehicle ? `vehicle ${m.metadata.vehicle}` : "";
      if (m.capabilities?.includes("clientPublish")) {
        sendJson({ op: "advertise", channels: [{ id: COMMAND_CHANNEL, topic: COMMAND_TOPIC, encoding: "traverse.wire", schemaName: "traverse.OperatorDatagram" }] });
      }
      break;
    case "advertise":
      for (const c of m.channels) {
        state.topics.set(c.topic, c);
        state.byId.set(c.id, c);
      }
      onAdvertised();
      break;
    case "unadvertise":
      // A replay that ended: the station takes its channel back, and its subscription with it.
      for (const id of m.channelIds) {
        const c = state.byId.get(id);
        if (c) {
          state.topics.delete(c.topic);
          const sub = state.subByTopic.get(c.topic);
          if (sub !== undefined) state.subs.delete(sub);
          state.subByTopic.delete(c.topic);
        }
        state.byId.delete(id);
      }
      break;
    case "status":
      state.statuses.push(m);
      addEvent(m.level >= 2 ? "error" : m.level === 1 ? "warn" : "info", `station: ${m.message}`);
      break;
    default:
      break;
  }
}

const decoder = new TextDecoder();
function onBinary(buffer) {
  const view = new DataView(buffer);
  if (view.getUint8(0) !== 1) return;
  const topic = state.subs.get(view.getUint32(1, true));
  if (!topic) return;
  const stamp = view.getBigUint64(5, true);
  const text = decoder.decode(new Uint8Array(buffer, 13));
  let value;
  try {
    value = JSON.parse(text);
  } catch {
    return;
  }
  state.latest.set(topic, { value, text, stamp });
  state.counts.set(topic, (state.counts.get(topic) ?? 0) + 1);
  if (HISTORY.has(topic)) {
    const list = state.history.get(topic) ?? [];
    list.push({ value, stamp });
    if (list.length > HISTORY_LENGTH) list.splice(0, list.length - HISTORY_LENGTH);
    state.history.set(topic, list);
  }
  onMessage(topic, value, text, stamp);
}

// The topics this page always shows; the map layer, channel and plot ones follow the pickers.
function onAdvertised() {
  const names = [...state.topics.keys()].sort();
  for (const t of names) {
    const c = state.topics.get(t);
    if (c.schemaName === "NodeStatus" || c.schemaName === "HierarchyStatus" || c.schemaName === "OperatorLinkStatus") subscribe(t);
  }
  for (const t of ["/traverse/executive.timing", "/traverse/operator.link", "/traverse/pose.global", "/traverse/vehicle.status", "/traverse/drive.command", "/traverse/waypoints",
    "/pose", "/plan", "/driven_path", "/tf", "/log", "/camera/left", "/camera/right", REPLAY_TOPIC]) subscribe(t);
  fillPickers(names);
  selectMapLayer();
  selectChannel();
  selectPlot();
}

function onMessage(topic, value, text, stamp) {
  if (topic === "/camera/left" || topic === "/camera/right") return showImage(topic, value);
  if (topic.startsWith("/wm1/") || topic.startsWith("/wm2/")) {
    state.grids.set(topic, value);
    return drawMap();
  }
  if (topic === "/plan") return (state.plan = value), drawMap();
  if (topic === "/driven_path") return (state.driven = value), drawMap();
  if (topic === "/pose") return (state.pose = value), drawMap();
  if (topic === "/tf") return onTransforms(value);
  if (topic === "/log") return addEvent(["", "debug", "info", "warn", "error", "error"][value.level] ?? "info", value.message);
  if (topic === REPLAY_TOPIC) showReplay(value);
  if (topic === "/traverse/executive.timing") showTiming(value);
  if (topic === "/traverse/operator.link" || state.topics.get(topic)?.schemaName === "OperatorLinkStatus") showLink(value, text);
  if (topic === "/traverse/pose.global") showMission(value);
  const schema = state.topics.get(topic)?.schemaName;
  if (schema === "NodeStatus" || schema === "HierarchyStatus") showHierarchy();
  if (topic === $("channel-select").value) showChannel(topic, value);
  if (topic === state.plot.topic) addPlotPoint(value, stamp);
}

// ------------------------------------------------------------------------------------------------
// Replay: where a stepped replay stands on the recorded clock, and its step controls
function showReplay(value) {
  state.replay = value;
  $("replay").hidden = false;
  const seconds = (ns) => (Number(ns) / 1e9).toFixed(3);
  $("replay-time").textContent = `t ${seconds(value.stamp_ns)} s`;
  const mode = $("replay-mode");
  mode.textContent = REPLAY_MODES[value.mode] ?? `mode ${value.mode}`;
  mode.className = "badge " + (value.mode === 1 ? "ok" : value.mode === 0 ? "warn" : "");
  const next = Number(value.next_release_ns) >= 0 ? `next ${seconds(value.next_release_ns)} s` : "no release left";
  const refused = value.commands_refused ? `, ${value.commands_refused} refused (last: ${REFUSALS[value.last_refusal] ?? value.last_refusal})` : "";
  const holder = value.holder_id ? (value.holder_id === state.operatorId ? "this page" : `operator ${value.holder_id}`) : "nobody";
  $("replay-info").textContent = `${value.releases} releases run, ${next}, end ${seconds(value.end_ns)} s; ${value.commands_obeyed} commands obeyed${refused}; control: ${holder}`;
  for (const id of ["replay-step", "replay-run-to", "replay-continue"]) $(id).disabled = !state.key || value.mode === 2;
}

// One write to replay.control, after taking the replay's control when this page lacks it (the
// replay's gate obeys the holder alone, as the vehicle's does).
function replayCommand(field, value) {
  if (!state.replay) return result("not attached to a replay");
  if (state.replay.holder_id !== state.operatorId) sendCommand("take_control");
  sendCommand("write_buffer", { channel: REPLAY_CONTROL, field, value });
}

// ------------------------------------------------------------------------------------------------
// Cameras
function showImage(topic, value) {
  const id = topic === "/camera/left" ? "camera-left" : "camera-right";
  $(id).src = `data:image/${value.format};base64,${value.data}`;
  $(`${id}-info`).textContent = `${value.timestamp.sec}.${String(value.timestamp.nsec).padStart(9, "0").slice(0, 2)} s`;
}

// ------------------------------------------------------------------------------------------------
// Map layers, plan and driven path
const MAP_SIZE = 400;
function costColour(v) {
  if (v === 254) return [51, 51, 51];
  if (v === 255) return [255, 0, 255];
  const t = Math.min(v, 250) / 250;
  if (t < 0.5) {
    const u = t / 0.5;
    return [40 + 180 * u, 170 + 30 * u, 70 - 30 * u];
  }
  const u = (t - 0.5) / 0.5;
  return [220, 200 - 150 * u, 40];
}

function decodeGrid(grid) {
  const raw = atob(grid.data);
  const bytes = new Uint8Array(raw.length);
  for (let i = 0; i < raw.length; i++) bytes[i] = raw.charCodeAt(i);
  const cols = grid.column_count;
  const rows = grid.row_stride > 0 ? Math.floor(bytes.length / grid.row_stride) : 0;
  const field = grid.fields[0] ?? { type: 1, offset: 0 };
  const view = new DataView(bytes.buffer);
  const at = (col, row) => {
    const o = row * grid.row_stride + col * grid.cell_stride + field.offset;
    switch (field.type) {
      case 1: return view.getUint8(o);
      case 2: return view.getInt8(o);
      case 3: return view.getUint16(o, true);
      case 4: return view.getInt16(o, true);
      case 5: return view.getUint32(o, true);
      case 6: return view.getInt32(o, true);
      case 7: return view.getFloat32(o, true);
      default: return view.getFloat64(o, true);
    }
  };
  // Elevation's -32768 is msg::kElevationUnknown: no ground seen there.
  const unknown = field.name === "elevation_cm" ? -32768 : null;
  return { cols, rows, at, cost: field.name === "cost", unknown };
}

// World (the grid's frame) <-> canvas pixels.
function mapGeometry(grid, cols, rows) {
  const x0 = grid.pose.position.x;
  const y0 = grid.pose.position.y;
  const c = grid.cell_size.x;
  const scale = MAP_SIZE / Math.max(cols, rows);
  return {
    toPixel: (x, y) => [((x - x0) / c) * scale, MAP_SIZE - ((y - y0) / c) * scale],
    toWorld: (px, py) => [x0 + (px / scale) * c, y0 + ((MAP_SIZE - py) / scale) * c],
    frame: grid.frame_id,
  };
}

function localToFrame(frame, x, y) {
  if (frame === "local") return [x, y];
  const t = state.utmFromLocal;
  if (!t) return null;
  const c = Math.cos(t.yaw), s = Math.sin(t.yaw);
  return [t.x + c * x - s * y, t.y + s * x + c * y];
}

function frameToUtm(frame, x, y) {
  return frame === "utm" ? [x, y] : localToFrame("utm", x, y);
}

function utmToFrame(frame, e, n) {
  if (frame === "utm") return [e, n];
  const t = state.utmFromLocal;
  if (!t) return null;
  const dx = e - t.x, dy = n - t.y, c = Math.cos(t.yaw), s = Math.sin(t.yaw);
  return [c * dx + s * dy, -s * dx + c * dy];
}

function drawMap() {
  const canvas = $("map");
  const ctx = canvas.getContext("2d");
  const topic = `/${state.map.level}/${state.map.layer}`;
  const grid = state.grids.get(topic);
  ctx.fillStyle = "#000";
  ctx.fillRect(0, 0, MAP_SIZE, MAP_SIZE);
  if (!grid) {
    $("map-info").textContent = state.topics.has(topic) ? "waiting for the layer" : "no such layer";
    return;
  }
  const { cols, rows, at, cost, unknown } = decodeGrid(grid);
  const image = ctx.createImageData(cols, rows);
  let lo = Infinity, hi = -Infinity;
  if (!cost) for (let r = 0; r < rows; r++) for (let col = 0; col < cols; col++) { const v = at(col, r); if (v !== unknown) { lo = Math.min(lo, v); hi = Math.max(hi, v); } }
  for (let r = 0; r < rows; r++) {
    for (let col = 0; col < cols; col++) {
      const v = at(col, r);
      const grey = v === unknown ? 51 : hi > lo ? 40 + (215 * (v - lo)) / (hi - lo) : 128;
      const rgb = cost ? costColour(v) : [grey, grey, grey];
      const o = ((rows - 1 - r) * cols + col) * 4; // row 0 is south: the bottom of the picture
      image.data[o] = rgb[0];
      image.data[o + 1] = rgb[1];
      image.data[o + 2] = rgb[2];
      image.data[o + 3] = 255;
    }
  }
  const scratch = new OffscreenCanvas(cols, rows);
  scratch.getContext("2d").putImageData(image, 0, 0);
  ctx.imageSmoothingEnabled = false;
  const scale = MAP_SIZE / Math.max(cols, rows);
  ctx.drawImage(scratch, 0, 0, cols * scale, rows * scale);
  const g = mapGeometry(grid, cols, rows);
  const line = (poses, colour, width) => {
    if (!poses?.poses?.length) return;
    ctx.strokeStyle = colour;
    ctx.lineWidth = width;
    ctx.beginPath();
    let started = false;
    for (const p of poses.poses) {
      const w = localToFrame(g.frame, p.position.x, p.position.y);
      if (!w) return;
      const [px, py] = g.toPixel(w[0], w[1]);
      if (started) ctx.lineTo(px, py);
      else ctx.moveTo(px, py), (started = true);
    }
    ctx.stroke();
  };
  if ($("show-driven").checked) line(state.driven, "#fff", 2);
  if ($("show-plan").checked) line(state.plan, "#4df", 2);
  if (state.pose) {
    const p = state.pose.pose;
    const yaw = 2 * Math.atan2(p.orientation.z, p.orientation.w);
    const w = localToFrame(g.frame, p.position.x, p.position.y);
    if (w) {
      const [px, py] = g.toPixel(w[0], w[1]);
      const heading = yaw + (g.frame === "utm" && state.utmFromLocal ? state.utmFromLocal.yaw : 0);
      ctx.fillStyle = "#ff0";
      ctx.beginPath();
      ctx.moveTo(px + 9 * Math.cos(heading), py - 9 * Math.sin(heading));
      ctx.lineTo(px + 5 * Math.cos(heading + 2.4), py - 5 * Math.sin(heading + 2.4));
      ctx.lineTo(px + 5 * Math.cos(heading - 2.4), py - 5 * Math.sin(heading - 2.4));
      ctx.fill();
    }
  }
  // The goal sent (solid), and a point picked but not sent (dashed).
  for (const [goal, dash] of [[state.goal, []], [state.picked, [3, 3]]]) {
    const w = goal && utmToFrame(g.frame, goal.easting, goal.northing);
    if (!w) continue;
    const [px, py] = g.toPixel(w[0], w[1]);
    ctx.strokeStyle = "#f80";
    ctx.lineWidth = 2;
    ctx.setLineDash(dash);
    ctx.beginPath();
    ctx.arc(px, py, 6, 0, 2 * Math.PI);
    ctx.stroke();
    ctx.setLineDash([]);
  }
  const range = cost ? "" : hi >= lo ? `, ${grid.fields[0]?.name} ${lo}..${hi} (dark..light)` : ", nothing measured yet";
  $("map-info").textContent = `${grid.frame_id} frame, ${cols} x ${rows} x ${grid.cell_size.x} m${range}`;
}

function onTransforms(value) {
  for (const t of value.transforms) {
    if (t.parent_frame_id === "utm" && t.child_frame_id === "local") {
      state.utmFromLocal = { x: t.translation.x, y: t.translation.y, yaw: 2 * Math.atan2(t.rotation.z, t.rotation.w) };
    }
  }
}

function onMapClick(event) {
  const canvas = $("map");
  const rect = canvas.getBoundingClientRect();
  const px = ((event.clientX - rect.left) * MAP_SIZE) / rect.width;
  const py = ((event.clientY - rect.top) * MAP_SIZE) / rect.height;
  const grid = state.grids.get(`/${state.map.level}/${state.map.layer}`);
  if (!grid) return;
  const { cols, rows } = decodeGrid(grid);
  const g = mapGeometry(grid, cols, rows);
  const [x, y] = g.toWorld(px, py);
  const utm = frameToUtm(g.frame, x, y);
  if (!utm) return addEvent("warn", "no UTM transform yet (no global pose): type the goal instead");
  $("goal-easting").value = utm[0].toFixed(2);
  $("goal-northing").value = utm[1].toFixed(2);
  state.picked = { easting: utm[0], northing: utm[1] };
  drawMap();
}

function selectMapLayer() {
  const level = $("map-level").value;
  const layers = [...state.topics.keys()].filter((t) => t.startsWith(`/${level}/`)).map((t) => t.slice(level.length + 2));
  const picker = $("map-layer");
  const current = picker.value || state.map.layer;
  picker.innerHTML = layers.map((l) => `<option value="${l}">${l}</option>`).join("");
  picker.value = layers.includes(current) ? current : layers[0] ?? "";
  for (const t of state.subByTopic.keys()) if ((t.startsWith("/wm1/") || t.startsWith("/wm2/")) && t !== `/${level}/${picker.value}`) unsubscribe(t);
  state.map = { level, layer: picker.value };
  subscribe(`/${level}/${picker.value}`);
  drawMap();
}

// ------------------------------------------------------------------------------------------------
// Hierarchy, timing, link, mission
function nodeStatus(name) {
  return state.latest.get(`/traverse/${name}.status`);
}

function hierarchyEntry(name) {
  for (const [topic, c] of state.topics) {
    if (c.schemaName !== "HierarchyStatus") continue;
    const h = state.latest.get(topic)?.value;
    const e = h?.entries?.slice(0, h.count).find((x) => x.name === name);
    if (e) return e;
  }
  return null;
}

const heartbeats = new Map(); // node -> {beat, since}
function nodeView(name) {
  const s = nodeStatus(name)?.value;
  const entry = hierarchyEntry(name);
  if (!s && !entry) return { colour: "grey", text: "no status", detail: "" };
  const stateName = STATES[(s ?? entry).state] ?? "?";
  let health = entry ? HEALTH[entry.health] : "ok";
  // A status whose heartbeat stopped is late even without the supervisor's view.
  const beat = s?.heartbeat ?? entry?.heartbeat;
  const now = performance.now();
  const h = heartbeats.get(name);
  if (!h || h.beat !== beat) heartbeats.set(name, { beat, since: now });
  else if (now - h.since > 3000 && stateName === "exec" && health === "ok") health = "late";
  let colour = stateName === "error" ? "red" : stateName === "exec" ? "green" : "blue";
  if (health === "late") colour = "amber";
  if (health === "dead" || health === "error") colour = "red";
  if (health === "not connected") colour = "grey";
  const mean = s?.cycle_mean_ns ?? entry?.cycle_mean_ns ?? 0;
  const max = s?.cycle_max_ns ?? entry?.cycle_max_ns ?? 0;
  const misses = s?.deadline_misses ?? entry?.deadline_misses ?? 0;
  return {
    colour,
    text: `${stateName}${health !== "ok" ? ", " + health : ""}`,
    detail: `beat ${beat} · cycle ${us(mean)}/${us(max)} µs · ${misses} missed${s?.state === 2 ? " · error " + s.error_code : ""}`,
  };
}

const COLOURS = { green: "var(--ok)", blue: "var(--done)", amber: "var(--warn)", red: "var(--bad)", grey: "var(--grey)" };
function showHierarchy() {
  const known = new Set();
  const render = (nodes) =>
    nodes.map(([name, children]) => {
      known.add(name);
      const v = nodeView(name);
      return `<li><span class="node" data-node="${name}" data-colour="${v.colour}" style="border-left-color:${COLOURS[v.colour]}"><span class="name">${name}</span><span class="state">${v.text}</span><span class="detail">${v.detail}</span></span>${children.length ? `<ul>${render(children)}</ul>` : ""}</li>`;
    }).join("");
  let html = render(TREE);
  // Any other node with a status channel, under the tree.
  const others = [...state.topics.entries()].filter(([t, c]) => c.schemaName === "NodeStatus" && t.endsWith(".status")).map(([t]) => t.slice(10, -7)).filter((n) => !known.has(n));
  if (others.length) html += render(others.map((n) => [n, []]));
  $("hierarchy").innerHTML = html;
}

const us = (ns) => (ns / 1e3).toFixed(ns < 1e5 ? 1 : 0);
function showTiming(t) {
  const ms = us;
  const rows = t.nodes.slice(0, t.node_count).map((n) => `<tr class="${n.deadline_misses ? "miss" : ""}" data-node="${n.name}"><td>${n.name}</td><td class="num">${ms(n.compute_p50_ns)}</td><td class="num">${ms(n.compute_p99_ns)}</td><td class="num">${ms(n.compute_max_ns)}</td><td class="num">${n.deadline_misses}</td></tr>`);
  $("timing").querySelector("tbody").innerHTML = rows.join("");
  const groups = t.groups.slice(0, t.group_count).map((g) => `${g.name}: wake p99 ${ms(g.wake_p99_ns)} µs, ${g.slips} slips`).join(" · ");
  $("timing-summary").textContent = `${t.deadline_misses} deadline misses, ${t.allocations_after_start} allocations after start. ${groups}`;
}

function showLink(value, text) {
  // last_counter may pass 2^53: read its digits, not the parsed Number.
  const m = /"last_counter":(\d+)/.exec(text);
  if (m) state.vehicleLastCounter = BigInt(m[1]);
  const holder = value.holder_id ?? 0;
  state.holding = holder !== 0 && holder === state.operatorId;
  const control = $("control-state");
  control.textContent = state.holding ? "in control" : holder ? `operator ${holder} in control` : "nobody in control";
  control.className = "badge " + (state.holding ? "ok" : holder ? "warn" : "");
  const refusedTotal = (value.refused ?? []).reduce((a, b) => a + b, 0);
  $("link-summary").textContent = [
    `${value.accepted} accepted, ${refusedTotal} refused`,
    holder ? `control: operator ${holder}${state.holding ? " (this page)" : ""}` : "nobody in control",
    `e-stop ${value.estop ? "LATCHED" : "off"}`,
    `paused ${value.paused ? "yes" : "no"}${value.link_lost ? " (link lost)" : ""}`,
    `behaviour ${value.behaviour_override < 0 ? "automatic" : value.behaviour_override}`,
    `last accepted ${VERBS[value.last_verb] ?? value.last_verb}`,
    refusedTotal ? `last refused: ${REFUSALS[value.last_refusal] ?? value.last_refusal}` : "",
    `key ${value.key_id}, counter ${m ? m[1] : value.last_counter}`,
  ].filter(Boolean).join(" · ");
  $("link-summary").className = value.estop ? "estop-on" : "";
  const counts = Object.values(value).find((v) => Array.isArray(v) && v.length >= 8 && v.every((x) => typeof x === "number"));
  if (counts) {
    $("link-refusals").querySelector("tbody").innerHTML = counts
      .map((c, i) => ({ c, name: REFUSALS[i] ?? `reason ${i}` }))
      .filter(({ c, name }) => name !== "none" || c > 0)
      .map(({ c, name }) => `<tr data-reason="${name}"><td>${name}</td><td class="num">${c}</td></tr>`)
      .join("");
  }
}

function showMission(global) {
  $("mission").textContent = global.valid ? `UTM ${global.utm_zone}${global.north ? "N" : "S"} ${global.easting_m.toFixed(1)} E ${global.northing_m.toFixed(1)} N` : "no global pose yet";
  if (global.valid && !$("goal-zone").dataset.touched) {
    $("goal-zone").value = global.utm_zone;
    $("goal-north").value = String(global.north);
  }
}

function addEvent(level, text) {
  const time = new Date().toISOString().slice(11, 19);
  state.events.push({ level, text, time });
  if (state.events.length > 200) state.events.shift();
  const li = document.createElement("li");
  li.className = level;
  li.textContent = `${time} ${text}`;
  const list = $("events");
  list.prepend(li);
  while (list.children.length > 200) list.lastChild.remove();
}

// ------------------------------------------------------------------------------------------------
// Any channel, field by field; a plot of any numeric field
function flatten(value, prefix = "", out = [], limit = 16) {
  if (Array.isArray(value)) {
    value.slice(0, limit).forEach((v, i) => flatten(v, `${prefix}[${i}]`, out, limit));
    if (value.length > limit) out.push([`${prefix}[${limit}..]`, `… ${value.length - limit} more`]);
  } else if (value !== null && typeof value === "object") {
    for (const [k, v] of Object.entries(value)) flatten(v, prefix ? `${prefix}.${k}` : k, out, limit);
  } else {
    out.push([prefix, value]);
  }
  return out;
}

function fillPickers(names) {
  const channels = names.filter((t) => t.startsWith("/traverse/"));
  const keep = (id) => $(id).value;
  const options = (list) => list.map((t) => `<option value="${t}">${t}</option>`).join("");
  const c = keep("channel-select"), p = keep("plot-channel");
  $("channel-select").innerHTML = options(channels);
  $("plot-channel").innerHTML = `<option value="">(choose a channel)</option>` + options(channels);
  $("channel-select").value = channels.includes(c) ? c : channels.includes("/traverse/vehicle.status") ? "/traverse/vehicle.status" : channels[0] ?? "";
  $("plot-channel").value = channels.includes(p) ? p : "";
  $("channel-names").innerHTML = channels.map((t) => `<option value="${t.slice(10)}">`).join("");
}

let shownChannel = "";
function selectChannel() {
  const topic = $("channel-select").value;
  if (shownChannel && shownChannel !== topic && !alwaysShown(shownChannel)) unsubscribe(shownChannel);
  shownChannel = topic;
  const c = state.topics.get(topic);
  $("channel-info").textContent = c ? c.schemaName : "";
  subscribe(topic);
  const latest = state.latest.get(topic);
  if (latest) showChannel(topic, latest.value);
  else $("channel-fields").querySelector("tbody").innerHTML = `<tr><td colspan="2">waiting for a message</td></tr>`;
}

function alwaysShown(topic) {
  return state.topics.get(topic)?.schemaName === "NodeStatus" || ["/traverse/executive.timing", "/traverse/operator.link", "/traverse/pose.global", "/traverse/vehicle.status", "/traverse/drive.command", "/traverse/waypoints"].includes(topic);
}

function showChannel(topic, value) {
  const rows = flatten(value).map(([k, v]) => `<tr><td>${k}</td><td>${typeof v === "number" && !Number.isInteger(v) ? v.toPrecision(7) : String(v)}</td></tr>`);
  $("channel-fields").querySelector("tbody").innerHTML = rows.join("");
  $("channel-info").textContent = `${state.topics.get(topic)?.schemaName ?? ""} · ${state.counts.get(topic) ?? 0} messages`;
}

function selectPlot() {
  const topic = $("plot-channel").value;
  if (state.plot.topic && state.plot.topic !== topic && state.plot.topic !== shownChannel && !alwaysShown(state.plot.topic)) unsubscribe(state.plot.topic);
  if (topic !== state.plot.topic) state.plot = { topic, field: "", points: [] };
  if (topic) subscribe(topic);
  const latest = state.latest.get(topic);
  fillPlotFields(latest?.value);
}

function fillPlotFields(value) {
  const picker = $("plot-field");
  const fields = value ? flatten(value, "", [], 8).filter(([, v]) => typeof v === "number").map(([k]) => k) : [];
  const current = picker.value;
  if (picker.options.length !== fields.length) {
    picker.innerHTML = fields.map((f) => `<option value="${f}">${f}</option>`).join("");
    picker.value = fields.includes(current) ? current : fields[0] ?? "";
  }
  state.plot.field = picker.value;
}

function fieldAt(value, path) {
  return path.split(/\.|\[|\]/).filter(Boolean).reduce((v, k) => (v == null ? v : v[k]), value);
}

function addPlotPoint(value, stamp) {
  if (!state.plot.field) fillPlotFields(value);
  const v = fieldAt(value, state.plot.field);
  if (typeof v !== "number") return;
  state.plot.points.push([Number(stamp) / 1e9, v]);
  if (state.plot.points.length > 1200) state.plot.points.shift();
  drawPlot();
}

function drawPlot() {
  const canvas = $("plot");
  const ctx = canvas.getContext("2d");
  const { width: w, height: h } = canvas;
  ctx.fillStyle = "#0e1013";
  ctx.fillRect(0, 0, w, h);
  const pts = state.plot.points;
  if (pts.length < 2) return;
  const t0 = pts[0][0], t1 = pts[pts.length - 1][0];
  let lo = Math.min(...pts.map((p) => p[1])), hi = Math.max(...pts.map((p) => p[1]));
  if (hi === lo) (hi += 1), (lo -= 1);
  const x = (t) => 50 + ((t - t0) / Math.max(t1 - t0, 1e-9)) * (w - 60);
  const y = (v) => h - 20 - ((v - lo) / (hi - lo)) * (h - 30);
  ctx.strokeStyle = "#45505d";
  ctx.strokeRect(50, 10, w - 60, h - 30);
  ctx.fillStyle = "#8b96a3";
  ctx.font = "11px sans-serif";
  ctx.fillText(hi.toPrecision(4), 2, 14);
  ctx.fillText(lo.toPrecision(4), 2, h - 20);
  ctx.fillText(`${(t1 - t0).toFixed(1)} s`, w - 50, h - 5);
  ctx.fillText(state.plot.field, 55, h - 5);
  ctx.strokeStyle = "#4df";
  ctx.beginPath();
  pts.forEach(([t, v], i) => (i ? ctx.lineTo(x(t), y(v)) : ctx.moveTo(x(t), y(v))));
  ctx.stroke();
}

// ------------------------------------------------------------------------------------------------
// Commands: built here, judged by the vehicle, whose verdict comes back in operator.link
let lastCounter = BigInt(sessionStorage.getItem("traverse.counter") ?? "0");
function sendCommand(verb, fields = {}) {
  if (!state.key) return result(`no key: ${verb} not sent`);
  if (!ws || ws.readyState !== WebSocket.OPEN) return result(`not connected: ${verb} not sent`);
  // A fresh tab starts from the clock (microseconds), so it is above any counter used so far
  // by this key in practice; the vehicle's high-water mark wins when it is higher.
  const floor = BigInt(Date.now()) * 1000n;
  const counter = wire.nextCounter(lastCounter > floor ? lastCounter : floor, state.vehicleLastCounter);
  let datagram;
  try {
    datagram = wire.encodeCommandDatagram({ operatorId: state.operatorId, verb, ...fields }, {
      keyId: state.key.keyId,
      counter,
      key: state.key.key,
      hmac: hmacSha256,
      timestampNs: BigInt(Date.now()) * 1000000n,
    });
  } catch (e) {
    return result(`${verb} not sent: ${e.message}`);
  }
  lastCounter = counter;
  sessionStorage.setItem("traverse.counter", String(counter));
  const frame = new Uint8Array(5 + datagram.length);
  frame[0] = 1; // clientPublish
  new DataView(frame.buffer).setUint32(1, COMMAND_CHANNEL, true);
  frame.set(datagram, 5);
  ws.send(frame);
  state.commandsSent++;
  if (verb !== "heartbeat") {
    result(`${verb} sent (counter ${counter}); the vehicle's verdict shows in the operator link`);
    addEvent("info", `sent ${verb}`);
  }
}

function result(text) {
  $("command-result").textContent = text;
}

function bindControls() {
  const on = (id, fn) => $(id).addEventListener("click", fn);
  on("estop", () => sendCommand("estop"));
  on("release-estop", () => sendCommand("release_estop"));
  on("take-control", () => sendCommand("take_control"));
  on("release-control", () => sendCommand("release_control"));
  on("start", () => sendCommand("start"));
  on("pause", () => sendCommand("pause"));
  on("resume", () => sendCommand("resume"));
  on("stop", () => sendCommand("stop"));
  on("set-goal", () => {
    const easting = Number($("goal-easting").value), northing = Number($("goal-northing").value);
    if (!$("goal-easting").value || !$("goal-northing").value) return result("set goal: give easting and northing");
    state.goal = { easting, northing };
    state.picked = null;
    drawMap();
    sendCommand("set_goal", { easting, northing, zone: Number($("goal-zone").value), north: Number($("goal-north").value) });
  });
  on("set-behaviour", () => sendCommand("behaviour_override", { behaviour: Number($("behaviour").value) }));
  on("write-buffer", () => sendCommand("write_buffer", { channel: $("write-channel").value, field: $("write-field").value, value: Number($("write-value").value) }));
  on("replay-step", () => replayCommand("step", 1));
  on("replay-run-to", () => {
    if (!$("replay-to").value) return result("run to: give a recorded time in seconds");
    replayCommand("run_to_s", Number($("replay-to").value));
  });
  on("replay-continue", () => replayCommand("to_end", 1));
  on("key-use", () => {
    try {
      useKey($("key-text").value);
      $("key-text").value = "";
    } catch (e) {
      result(`key not used: ${e.message}`);
    }
  });
  on("key-forget", () => {
    sessionStorage.removeItem("traverse.key");
    state.key = null;
    showKey();
  });
  $("key-file").addEventListener("change", async (e) => {
    const file = e.target.files[0];
    if (!file) return;
    try {
      useKey(await file.text());
    } catch (err) {
      result(`key not used: ${err.message}`);
    }
    e.target.value = "";
  });
  $("goal-zone").addEventListener("input", () => ($("goal-zone").dataset.touched = "1"));
  $("map").addEventListener("click", onMapClick);
  $("map-level").addEventListener("change", selectMapLayer);
  $("map-layer").addEventListener("change", selectMapLayer);
  $("show-plan").addEventListener("change", drawMap);
  $("show-driven").addEventListener("change", drawMap);
  $("channel-select").addEventListener("change", selectChannel);
  $("plot-channel").addEventListener("change", selectPlot);
  $("plot-field").addEventListener("change", () => {
    state.plot.field = $("plot-field").value;
    state.plot.points = [];
  });
  $("plot-clear").addEventListener("click", () => ((state.plot.points = []), drawPlot()));
}

// The control lease (docs/security.md): a holder that goes quiet loses control, so the page
// keeps it with a heartbeat while it holds it.
setInterval(() => {
  if (state.holding) sendCommand("heartbeat");
}, 2000);
setInterval(showHierarchy, 1000);

state.key = loadKey();
state.operatorId = operatorId();
bindControls();
showKey();
connect();
