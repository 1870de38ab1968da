// mrsynth play: the page of one play, drawn as SVG from the JSON API (no external code).
"use strict";

const SVG = "http://www.w3.org/2000/svg";
let task = null;          // GET /api/task
let state = null;         // GET /api/state
const nodes = new Map();  // node id -> GET /api/node/<id>
let expanded = new Set(); // graph nodes whose successors are shown
let pollTimer = null;

function el(tag, attrs = {}, text = null) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== null) e.textContent = text;
  return e;
}

function svg(tag, attrs = {}, text = null) {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== null) e.textContent = text;
  return e;
}

async function api(method, path, body) {
  const options = { method, headers: {} };
  if (body !== undefined) {
    options.headers["Content-Type"] = "application/json";
    options.body = JSON.stringify(body);
  }
  const response = await fetch(path, options);
  const data = await response.json();
  if (!response.ok) {
    const err = new Error(data.error || response.statusText);
    err.data = data;
    throw err;
  }
  return data;
}

function showError(message) {
  const box = document.getElementById("error");
  box.textContent = message;
  box.hidden = !message;
}

// ---------------------------------------------------------------- the workspace
function mapTransform() {
  const [xmin, ymin, xmax, ymax] = task.workspace.bounds;
  const span = Math.max(xmax - xmin, ymax - ymin);
  const scale = 560 / span, pad = 26;
  return {
    width: (xmax - xmin) * scale + 2 * pad, height: (ymax - ymin) * scale + 2 * pad,
    x: (x) => pad + (x - xmin) * scale, y: (y) => pad + (ymax - y) * scale, scale,
  };
}

function marker(shape, x, y, r, colour) {
  const common = { fill: colour, stroke: "#1b1b1b", "stroke-width": 1.5 };
  const pts = (list) => list.map(([a, b]) => `${x + a * r},${y + b * r}`).join(" ");
  if (shape === "s") return svg("rect", { ...common, x: x - r * 0.85, y: y - r * 0.85, width: r * 1.7, height: r * 1.7 });
  if (shape === "^") return svg("polygon", { ...common, points: pts([[0, -1.1], [1, 0.75], [-1, 0.75]]) });
  if (shape === "v") return svg("polygon", { ...common, points: pts([[0, 1.1], [1, -0.75], [-1, -0.75]]) });
  if (shape === "D") return svg("polygon", { ...common, points: pts([[0, -1.1], [1, 0], [0, 1.1], [-1, 0]]) });
  return svg("circle", { ...common, cx: x, cy: y, r: r * 0.9 });
}

function drawMap() {
  const map = document.getElementById("map");
  map.replaceChildren();
  if (!task.workspace) {
    map.setAttribute("viewBox", "0 0 400 60");
    map.append(svg("text", { x: 10, y: 35, class: "region-name" }, "no workspace: a slugs file"));
    return;
  }
  const t = mapTransform();
  map.setAttribute("viewBox", `0 0 ${t.width} ${t.height}`);
  const defs = svg("defs");
  for (const r of task.robots) {
    const m = svg("marker", { id: `arrow-${r.name}`, viewBox: "0 0 10 10", refX: 8, refY: 5,
                              markerWidth: 7, markerHeight: 7, orient: "auto-start-reverse" });
    m.append(svg("path", { d: "M 0 0 L 10 5 L 0 10 z", fill: r.colour }));
    defs.append(m);
  }
  map.append(defs);
  const point = {};
  for (const region of task.workspace.regions) {
    point[region.name] = [t.x(region.point[0]), t.y(region.point[1])];
    const pts = region.polygon.map(([x, y]) => `${t.x(x)},${t.y(y)}`).join(" ");
    map.append(svg("polygon", { points: pts, class: "region", "data-region": region.name }));
  }
  for (const [a, b] of task.workspace.adjacency) {
    const [x0, y0] = point[a], [x1, y1] = point[b];
    map.append(svg("line", { x1: x0, y1: y0, x2: x1, y2: y1, class: "adjacent" }));
  }
  for (const region of task.workspace.regions) {
    const poly = region.polygon;
    const xs = poly.map((p) => t.x(p[0])), ys = poly.map((p) => t.y(p[1]));
    map.append(svg("text", { x: Math.min(...xs) + 6, y: Math.min(...ys) + 16, class: "region-name" }, region.name));
  }
  const colour = Object.fromEntries(task.robots.map((r) => [r.name, r.colour]));
  const rings = {};
  for (const g of task.workspace.goals) {
    const [x, y] = point[g.region];
    const k = rings[g.region] = (rings[g.region] || 0) + 1;
    const radius = t.scale * (0.07 + 0.03 * (k - 1)) * 1.6;
    const pursued = state.pursued && state.pursued.index === g.goal - 1;
    map.append(svg("circle", { cx: x, cy: y, r: radius, fill: "none", stroke: colour[g.robot] || "#444",
                               "stroke-width": pursued ? 3 : 2, "stroke-dasharray": pursued ? "" : "5 3" }));
    map.append(svg("text", { x: x + radius * 0.75, y: y - radius * 0.75, fill: colour[g.robot] || "#444",
                             "font-size": 13, "font-weight": 700 }, `G${g.goal}`));
  }
  const here = {};
  for (const r of state.robots) here[r.in] = (here[r.in] || 0) + 1;
  const seen = {};
  task.robots.forEach((info) => {
    const r = state.robots.find((x) => x.name === info.name);
    if (!r) return;
    const k = seen[r.in] = (seen[r.in] || 0) + 1;
    const shift = here[r.in] > 1 ? (k - 1.5) * 26 : 0;
    const [x, y] = point[r.in];
    const g = svg("g", { class: "robot", "data-robot": r.name, "data-in": r.in, "data-heading": r.heading });
    if (r.moving) {
      const [tx, ty] = point[r.heading];
      const dx = tx - x, dy = ty - y, len = Math.hypot(dx, dy) || 1;
      g.append(svg("line", { x1: x + shift + dx / len * 16, y1: y + dy / len * 16, x2: tx - dx / len * 14, y2: ty - dy / len * 14,
                             stroke: info.colour, "stroke-width": 3, "marker-end": `url(#arrow-${info.name})` }));
      const target = task.workspace.regions.find((q) => q.name === r.heading);
      const pts = target.polygon.map(([px, py]) => `${t.x(px)},${t.y(py)}`).join(" ");
      g.append(svg("polygon", { points: pts, fill: info.colour, "fill-opacity": 0.08, stroke: info.colour,
                                "stroke-width": 2, "stroke-dasharray": "6 4" }));
    }
    g.append(marker(info.marker, x + shift, y, 12, info.colour));
    g.append(svg("title", {}, `${r.name} in ${r.in}` + (r.moving ? `, heading to ${r.heading}` : "")));
    map.append(g);
  });
}

function drawLegend() {
  const legend = document.getElementById("legend");
  legend.replaceChildren();
  for (const r of task.robots) {
    const s = state.robots.find((x) => x.name === r.name);
    const chip = el("span", { class: "chip", "data-robot": r.name });
    chip.append(el("span", { class: "dot", style: `background:${r.colour}` }));
    chip.append(document.createTextNode(
      s ? `${r.name} in ${s.in}` + (s.moving ? ` → heading to ${s.heading}` : " (still)") : r.name));
    legend.append(chip);
  }
  const signals = document.getElementById("signals");
  signals.replaceChildren();
  for (const [name, value] of Object.entries(state.values)) {
    if (typeof value !== "boolean") continue;
    signals.append(el("span", { class: "signal" + (value ? " on" : ""), "data-name": name },
                      `${name}: ${value ? "on" : "off"}`));
  }
}

// ---------------------------------------------------------------- status, moves, steps
function drawStatus() {
  const status = document.getElementById("status");
  status.replaceChildren();
  if (state.pursued) {
    const p = state.pursued;
    const line = el("div");
    line.append(document.createTextNode("The controller pursues "));
    line.append(el("span", { class: "goal" }, `G${p.index + 1}: ${p.goal.short}`));
    const bits = [];
    if (p.rank !== null && p.rank !== undefined) bits.push(`rank ${p.rank}`);
    if (p.fewest_steps !== null && p.fewest_steps !== undefined) bits.push(`at least ${p.fewest_steps} step${p.fewest_steps === 1 ? "" : "s"} away`);
    if (bits.length) line.append(document.createTextNode(` (${bits.join(", ")})`));
    status.append(line);
  }
  const last = state.history[state.history.length - 1];
  if (last && last.step > 0) {
    const answer = last.answer || "nothing changes";
    status.append(el("div", { id: "last-step" }, state.player === "environment"
      ? `Step ${last.step}: you played ${last.label}; the controller answered: ${answer}.`
      : `Step ${last.step}: the environment played ${answer}; you moved: ${last.label}.`));
  }
  if (state.goals_met.length) {
    status.append(el("div", { class: "met" }, `✓ met on the last step: ${state.goals_met.join("; ")}`));
  }
  const verdict = document.getElementById("verdict");
  const v = state.verdict;
  if (v && v.message) {
    verdict.hidden = false;
    verdict.className = v.stuck ? "stuck" : "hint";
    verdict.replaceChildren();
    verdict.append(el("div", {}, v.message));
    if (v.stuck && v.lost.length) {
      verdict.append(el("div", { class: "lost" }, "Lost guarantee: " + v.lost.map((g) => g.label).join("; ")));
    }
  } else {
    verdict.hidden = true;
  }
  document.getElementById("step-no").textContent = `step ${state.step}, node ${state.node}`;
}

function drawMoves() {
  const opponent = document.getElementById("opponent");
  const title = document.getElementById("moves-title");
  if (state.player === "system") {
    title.textContent = "Your move: the robots";
    opponent.hidden = false;
    opponent.textContent = `The environment plays: ${state.opponent_move || "(no move: it has won)"}`;
  } else {
    title.textContent = "Your move: the environment";
    opponent.hidden = true;
  }
  const list = document.getElementById("moves");
  list.replaceChildren();
  for (const m of state.moves) {
    const row = el("div", { class: "move " + (m.legal ? "legal" : "illegal") });
    const button = el("button", { type: "button", "data-legal": m.legal }, m.label);
    button.addEventListener("click", () => play(m.values));
    if (m.broken.length) button.title = "breaks " + m.broken.map((b) => b.label).join("; ");
    row.append(button);
    if (m.broken.length) row.append(el("span", { class: "why" }, "breaks " + m.broken.map((b) => b.short).join("; ")));
    else if (!m.legal) row.append(el("span", { class: "why" }, "not a step of the controller"));
    list.append(row);
  }
  if (state.truncated) list.append(el("p", { class: "hint" }, "too many moves to list: the legal ones are shown"));
  if (!state.moves.length) list.append(el("p", {}, "no move"));
  document.getElementById("undo").disabled = !state.can_undo;
  const starts = document.getElementById("starts");
  starts.hidden = state.starts.length < 2;
  if (!starts.hidden && starts.options.length !== state.starts.length) {
    starts.replaceChildren(...state.starts.map((s) => el("option", { value: s.node }, `start: ${s.label}`)));
  }
  document.getElementById("save-events").hidden = state.kind !== "strategy";
}

// A move put together name by name (for steps with many moves); the server checks it.
let composed = {};

function sameMove(a, b) {
  return Object.keys(a).every((k) => a[k] === b[k]) && Object.keys(b).every((k) => a[k] === b[k]);
}

function drawComposer() {
  const box = document.getElementById("compose");
  box.replaceChildren(el("span", { class: "lead" }, "or compose:"));
  for (const name of task.names) {
    const value = composed[name];
    if (typeof value === "boolean") {
      const b = el("button", { type: "button", class: "toggle" + (value ? " on" : ""), "data-name": name },
                   `${name}: ${value ? "on" : "off"}`);
      b.addEventListener("click", () => { composed[name] = !composed[name]; drawComposer(); });
      box.append(b);
    } else {
      const choices = [...new Set([state.values[name], ...state.moves.map((m) => m.values[name])])];
      const select = el("select", { "data-name": name, "aria-label": name });
      for (const c of choices) {
        const o = el("option", { value: String(c) }, `${name} = ${c}`);
        if (c === value) o.selected = true;
        select.append(o);
      }
      select.addEventListener("change", () => {
        composed[name] = choices.find((c) => String(c) === select.value);
        drawComposer();
      });
      box.append(select);
    }
  }
  const match = state.moves.find((m) => sameMove(m.values, composed));
  const text = !match ? "not listed: the server will check it"
    : match.legal ? `→ ${match.label}` : `→ ${match.label}: breaks ${match.broken.map((b) => b.short).join("; ")}`;
  box.append(el("span", { class: "preview" + (match && !match.legal ? " bad" : "") }, text));
  const go = el("button", { type: "button", id: "play-composed" }, "Play");
  go.addEventListener("click", () => play({ ...composed }));
  box.append(go);
}

function drawHistory() {
  const env = state.player === "environment";
  const head = document.querySelector("#history thead tr");
  head.replaceChildren(el("th", {}, "#"), el("th", {}, env ? "environment (you)" : "environment"),
                       el("th", {}, env ? "controller" : "robots (you)"));
  const body = document.querySelector("#history tbody");
  body.replaceChildren();
  for (const row of state.history) {
    const tr = el("tr");
    tr.append(el("td", {}, String(row.step)));
    if (row.step === 0) {
      tr.append(el("td", { colspan: 2 }, "start: " + row.answer));
    } else {
      const answer = row.answer || "nothing changes";
      for (const text of env ? [row.label, answer] : [answer, row.label]) tr.append(el("td", {}, text));
    }
    body.append(tr);
  }
}

function drawExplanation() {
  const box = document.getElementById("explain");
  if (state.kind !== "counterstrategy") { box.hidden = true; return; }
  box.hidden = false;
  box.replaceChildren(el("h2", {}, "Why: mrsynth explain"));
  const e = state.explanation;
  if (!e) {
    box.append(el("p", {}, state.explanation_error ? `no explanation: ${state.explanation_error}` : "computing the unrealizable core…"));
    return;
  }
  const list = (items) => {
    const ul = el("ul");
    for (const item of items) ul.append(el("li", { class: "mono" }, item.label));
    return ul;
  };
  box.append(el("div", {}, `Unrealizable core (${e.core.length} lines; without any one of them the task is realizable):`));
  box.append(list(e.core));
  if (e.kind === "livelock") {
    const d = el("div");
    d.append(el("span", { class: "kind" }, "Livelock: "), document.createTextNode(
      `the environment keeps ${e.goals.map((g) => g.short).join(", ")} from ever being met; the lines that keep it away:`));
    box.append(d, list(e.conflict));
  } else if (e.kind === "deadlock") {
    const d = el("div");
    d.append(el("span", { class: "kind" }, "Deadlock: "), document.createTextNode("the lines that leave the robots no move:"));
    box.append(d, list(e.conflict));
  }
  if (e.suggestions && e.suggestions.length) {
    box.append(el("div", {}, "Suggestions:"));
    box.append(list(e.suggestions.map((s) => ({ label: s }))));
  }
}

// ---------------------------------------------------------------- the controller graph
async function nodeInfo(id) {
  if (!nodes.has(id)) nodes.set(id, await api("GET", `/api/node/${id}`));
  return nodes.get(id);
}

async function drawGraph() {
  const graph = document.getElementById("graph");
  const root = state.node;
  nodes.set(root, state.graph);
  const layers = [[root]], placed = new Map([[root, [0, 0]]]), edges = [], labels = new Map();
  for (let depth = 0; depth < layers.length && depth < 6; depth++) {
    const next = [];
    for (const id of layers[depth]) {
      if (depth > 0 && !expanded.has(id)) continue;
      const info = await nodeInfo(id);
      for (const s of info.successors) {
        edges.push([id, s.id, s.edge]);
        if (!labels.has(s.id)) labels.set(s.id, s.label);
        if (!placed.has(s.id)) { placed.set(s.id, [depth + 1, next.length]); next.push(s.id); }
      }
    }
    if (next.length) layers.push(next);
  }
  const W = 236, H = 40, GX = 70, GY = 22;
  const rows = Math.max(...layers.map((l) => l.length));
  const height = Math.max(rows * (H + GY) + 30, 120);
  const width = layers.length * (W + GX) + 10;
  graph.setAttribute("viewBox", `0 0 ${width} ${height}`);
  graph.setAttribute("width", width);  // at its natural size: a large neighbourhood scrolls
  graph.setAttribute("height", height);
  graph.replaceChildren();
  const pos = (id) => {
    const [d, k] = placed.get(id);
    const n = layers[d].length;
    // centred when it fits, from the top when the neighbourhood scrolls (the current node in view)
    const top = height > 560 ? 16 : (height - n * (H + GY) + GY) / 2;
    return [10 + d * (W + GX), top + k * (H + GY)];
  };
  const labelled = new Set(), back = new Map();
  for (const [a, b, text] of edges) {
    const [ax, ay] = pos(a), [bx, by] = pos(b);
    const [da] = placed.get(a), [db] = placed.get(b);
    if (db <= da) {  // an edge back (or across): named beside its source, not drawn
      if (!back.has(a)) back.set(a, []);
      back.get(a).push(b);
      continue;
    }
    const d = `M ${ax + W} ${ay + H / 2} C ${ax + W + GX / 2} ${ay + H / 2}, ${bx - GX / 2} ${by + H / 2}, ${bx} ${by + H / 2}`;
    graph.append(svg("path", { d, class: "gedge" }));
    if (db === da + 1 && !labelled.has(b)) {
      labelled.add(b);
      graph.append(svg("text", { x: bx + 4, y: by - 4, class: "glabel" }, text.length > 38 ? text.slice(0, 37) + "…" : text));
    }
  }
  for (const [id] of placed) {
    const [x, y] = pos(id);
    const info = nodes.get(id);
    const cls = "gnode" + (id === root ? " current" : "") + (expanded.has(id) ? " expanded" : "");
    const g = svg("g", { class: cls, "data-node": id, transform: `translate(${x},${y})` });
    g.append(svg("rect", { width: W, height: H }));
    g.append(svg("text", { x: 8, y: 15, class: "nid" }, `n${id}` + (info && info.goal !== undefined && task.kind === "strategy" ? `  (G${info.goal + 1})` : "")));
    const label = info ? info.label : (labels.get(id) || "");
    g.append(svg("text", { x: 8, y: 31 }, label.length > 40 ? label.slice(0, 39) + "…" : label));
    if (back.has(id)) {
      const to = [...new Set(back.get(id))].map((n) => (n === id ? "itself" : `n${n}`)).join(", ");
      g.append(svg("text", { x: W - 8, y: 15, "text-anchor": "end", class: "glabel" }, `also → ${to}`));
    }
    const into = edges.find(([a, b]) => b === id && a !== id);
    g.append(svg("title", {}, `node ${id}: ${label}` + (into ? `\nreached by: ${into[2]}` : "")));
    if (id !== root) g.addEventListener("click", () => toggle(id));
    graph.append(g);
  }
}

async function toggle(id) {
  if (expanded.has(id)) expanded.delete(id); else { await nodeInfo(id); expanded.add(id); }
  await drawGraph();
}

// ---------------------------------------------------------------- actions
async function refresh(newState) {
  state = newState || await api("GET", "/api/state");
  if (!task) task = await api("GET", "/api/task");
  expanded = new Set([...expanded].filter((id) => nodes.has(id)));
  composed = Object.fromEntries(task.names.map((n) => [n, state.values[n]]));
  drawMap(); drawLegend(); drawStatus(); drawMoves(); drawComposer(); drawHistory(); drawExplanation();
  await drawGraph();
  document.body.dataset.stateId = state.state_id;
  clearTimeout(pollTimer);
  if (state.kind === "counterstrategy" && !state.explanation && !state.explanation_error) {
    pollTimer = setTimeout(() => refresh().catch((e) => showError(e.message)), 1500);
  }
}

async function act(path, body) {
  try {
    const next = await api("POST", path, { state: state.state_id, ...body });
    showError("");
    await refresh(next);
  } catch (err) {
    showError(err.message);
    if (err.data && err.data.status === 409) await refresh();
  }
}

function play(values) { return act("/api/step", { move: values }); }

async function main() {
  task = await api("GET", "/api/task");
  const who = task.player === "environment"
    ? "You play the environment; the controller answers."
    : "The task is unrealizable: you play the robots against the environment's counterstrategy.";
  document.getElementById("title").textContent = `${task.name} (${task.motion || "slugs"})`;
  document.getElementById("subtitle").textContent = `${who} ${task.kind} of ${task.nodes} nodes · ${task.spec || ""}`;
  document.title = `mrsynth play: ${task.name}`;
  document.getElementById("undo").addEventListener("click", () => act("/api/undo", {}));
  document.getElementById("restart").addEventListener("click", () => {
    const starts = document.getElementById("starts");
    act("/api/restart", starts.hidden ? {} : { start: Number(starts.value) });
  });
  await refresh();
  document.body.dataset.ready = "1";
}

main().catch((err) => showError(err.message));
