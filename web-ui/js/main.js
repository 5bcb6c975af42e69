// The redarm web UI: loads /arm.json and /protocol.json, speaks docs/websocket.md on /ws.
import { Arm } from "./kin.js";
import { ArmView, zoneLegend } from "./view.js";
import { Link } from "./link.js";
import { Protocol } from "./protocol.js";
import { Replies } from "./replies.js";
import { parseTokens, classify } from "./status.js";
import { Console } from "./console.js";
import { Health } from "./health.js";
import { Commands } from "./commands.js";
import { SequenceEditor } from "./sequence.js";
import { buildMovePanel } from "./move.js";

const $ = (id) => document.getElementById(id);
const metrics = { draws: [], statuses: [], statusCount: 0 }; // read by the browser tests
const app = (window.redarm = { metrics, pose: null, state: null });

tabs();
const wsUrl = `${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws`;
const link = (app.link = new Link(wsUrl));
const replies = new Replies(link);
let myId = null;
let armReady, protocol = new Protocol(null);

const con = new Console({ log: $("log"), form: $("kform"), input: $("kin"), showStatus: $("kstatus"),
  quiet: $("kquiet"), clear: $("kclear"), gaps: $("kgaps") }, protocol);
const health = new Health($("servos"), $("faults"), $("hnote"));
health.render();

// --- the link
link.addEventListener("state", ({ detail }) => renderConn(detail));
link.addEventListener("hello", ({ detail: m }) => {
  myId = m.client;
  renderMega(m.mega, m.mega_text);
  con.bridge(`connected as client ${m.client} (${m.role}); ${m.clients} client(s); bridge: ${m.bridge}`);
  if (m.status) onStatus(m.status, performance.now(), m.seq);
});
link.addEventListener("role", ({ detail: m }) => { renderConn({ state: link.state }); renderRole(m); });
link.addEventListener("line", ({ detail: { line, seq, ts } }) => {
  replies.onMega(line);
  if (line.startsWith("@status")) onStatus(line, ts, seq);
  else if (line.startsWith("@")) {
    health.fault(line);
    if (/^@(boot|reset)/.test(line)) replies.reset("the Mega restarted");
    if (line.startsWith("@stop")) {
      renderState("stopped"); // at once, not at the next @status
      if (metrics.stopClick) { metrics.stop_to_event_ms = performance.now() - metrics.stopClick; metrics.stopClick = 0; }
    }
    if (line.startsWith("@fault")) renderState("fault");
  }
  else if (classify(line) === "data" && /^(servo|bus|port|memory)\b/.test(line)) health.take(parseTokens(line), "reply", line);
  con.mega(line);
});
link.addEventListener("tx", ({ detail: m }) => {
  replies.onTx(m, myId);
  con.tx(m.line, m.client !== myId ? m.client : null);
});
link.addEventListener("error", ({ detail: m }) => {
  replies.onRejected(m);
  con.bridge(`bridge refused “${m.line ?? ""}”: ${m.code}: ${m.text}`);
});
link.addEventListener("warn", ({ detail: m }) => con.bridge(`bridge: ${m.text}`));
link.addEventListener("mega", ({ detail: m }) => { renderMega(m.state, m.text); con.bridge(`Mega link ${m.state}: ${m.text}`); });
link.addEventListener("bye", ({ detail: m }) => con.bridge(`bridge closed the link: ${m.code} ${m.text}`));
link.addEventListener("gap", ({ detail: g }) => con.gap(g.missed, link.gaps));
link.addEventListener("state", ({ detail }) => { if (detail.state === "offline") replies.reset("link lost"); });

$("conn").addEventListener("click", () => link.retryNow());
$("stop").addEventListener("click", () => { metrics.stopClick = performance.now(); link.stop(); replies.reset("stopped"); seq && seq.halt(); });
$("take").addEventListener("click", () => {
  const pin = link.hello && link.hello.pin ? prompt("PIN to take control") : null;
  link.take(pin || undefined);
});
con.onSend = (line) => {
  if (line === "!" || line === "?") { link.sendRaw(line); return; }
  replies.send(line).catch(() => {}); // the console shows the reply itself
};

// --- arm, protocol, controls
let view, cmds, seq, move;
armReady = Promise.all([fetchJson("/arm.json"), Protocol.load()]).then(([armDesc, proto]) => {
  protocol = con.protocol = proto;
  if (!armDesc) { banner("Cannot load /arm.json: the drawing and the joint limits are unknown.", true); return; }
  const arm = (app.arm = new Arm(armDesc));
  view = app.view = new ArmView($("view"), arm);
  view.onDrawn = (meta) => {
    if (meta.recv === undefined || meta.drawn) return;
    meta.drawn = true;
    metrics.draws.push({ seq: meta.seq, A: meta.A, wall_ms: Date.now(), recv_to_draw_ms: performance.now() - meta.recv });
    if (metrics.draws.length > 300) metrics.draws.shift();
  };
  view.request();
  cmds = app.cmds = new Commands(proto, arm);
  move = buildMovePanel({ arm, cmds, view, send, link, health });
  seq = new SequenceEditor($("slist"), {
    linesFor: (p) => cmds.pointLines(p),
    run: async (lines) => { for (const l of lines.concat(cmds.has("M400") ? ["M400"] : [])) await send(l); },
    note: $("snote"),
  });
  app.seq = seq;
  wireSequence(seq);
  listCommands(proto);
  $("hquery").hidden = !cmds.diag;
  $("hquery").textContent = cmds.diag ? `Read servo status (${cmds.diag})` : "";
  $("hquery").addEventListener("click", () => send(cmds.diag).then((r) => {
    for (const l of r.data) health.take(parseTokens(l), cmds.diag, l);
    health.render();
  }).catch((e) => { $("hnote").textContent = `${cmds.diag}: ${e.message}`; }));  // never silent
  if (!proto.ok) banner("The kernel's command table (/protocol.json) is not available: only the console and STOP work until it is.");
  computeZones(arm);
  renderConn({ state: link.state });
});

function send(line) {
  return replies.send(line).catch((e) => { move && move.note(e.message); throw e; });
}

// --- status: pose, state, drawing
function onStatus(line, recv, seqNo) {
  const t = parseTokens(line);
  metrics.statusCount++;
  metrics.statuses.push({ seq: seqNo, A: Number(t.A), wall_ms: Date.now() });
  if (metrics.statuses.length > 300) metrics.statuses.shift();
  app.state = t;
  const q = ["A", "B", "C", "D"].map((k) => Number(t[k]) || 0);
  app.pose = { A: q[0], B: q[1], C: q[2], D: q[3], Z: t.Z, G: t.G };
  $("hb").classList.toggle("on", metrics.statusCount % 2 === 0);
  renderState(t.state);
  health.take(t, "@status");
  if (!view) return;
  // MA..MD: the last angles the servos measured (docs/protocol.md), drawn as an outline during
  // motion to show the lag; at rest they may date from the move's last poll, so not then
  const meas = ["MA", "MB", "MC", "MD"].map((k) => t[k]);
  view.setMeasured(t.state === "moving" && meas.every((v) => typeof v === "number") ? meas : null);
  view.setPose(q, { recv, seq: seqNo, A: q[0], G: t.G });
  const f = (v, d = 1) => (typeof v === "number" ? v.toFixed(d) : "–");
  $("readout").textContent = `${t.state ?? "?"}  ${t.type ?? ""}\nx ${f(t.X)}  y ${f(t.Y)}  z ${f(t.Z)} mm\nφ ${f(t.R)}°  grip ${f(t.G, 0)} %  Q ${t.Q ?? "–"}`;
  if (move) move.status(t, q);
}

function renderState(s) {
  const el = $("state");
  el.textContent = s || "state ?";
  el.className = `chip ${{ idle: "good", holding: "good", moving: "move", stopped: "meh", fault: "bad" }[s] || ""}`;
  $("clear").hidden = !(s === "stopped" || s === "fault") || !cmds || !cmds.has("M999");
}

function renderConn({ state, why }) {
  const el = $("conn");
  const ctl = link.controlling;
  if (state === "online") {
    el.textContent = ctl ? "online · in control" : `online · observing${link.hello && link.hello.controller ? ` (client ${link.hello.controller} controls)` : ""}`;
    el.className = `chip ${ctl ? "good" : "meh"}`;
  } else if (state === "offline") {
    const s = Math.max(0, Math.round((link.retryAt - Date.now()) / 1000));
    el.textContent = `offline · retry in ${s} s`;
    el.title = `${why || ""} (click to retry now)`;
    el.className = "chip bad";
    clearTimeout(renderConn.t);
    renderConn.t = setTimeout(() => link.state === "offline" && renderConn({ state: "offline", why }), 500);
  } else {
    el.textContent = "connecting…";
    el.className = "chip";
  }
  $("take").hidden = state !== "online" || ctl;
  for (const id of ["joints", "cart", "tools"]) $(id).disabled = !ctl || !protocol.ok;
  for (const id of ["motors", "srun", "ssave", "kform"]) {
    const e = $(id);
    if (e.tagName === "FORM") e.querySelector("button").disabled = !ctl; else e.disabled = !ctl || !protocol.ok;
  }
  for (const id of ["ssave", "splay", "sload", "hquery"]) $(id).disabled = !ctl || !cmds;
}

function renderRole(m) { if (link.hello) link.hello.controller = m.controller; renderConn({ state: link.state }); }

function renderMega(state, text) {
  const el = $("mega");
  el.textContent = `Mega ${state}`;
  el.title = text || "";
  el.className = `chip ${{ up: "good", silent: "meh", noisy: "meh", absent: "bad" }[state] || ""}`;
}

function banner(text, bad) {
  const b = $("banner");
  b.hidden = false;
  b.textContent = text;
  b.classList.toggle("bad", !!bad);
}

// --- zones: computed from /arm.json in a worker (forward sampling, tens of ms unloaded),
// so they always match the arm served and never hold up the first paint or the controls
function computeZones(arm) {
  const show = (z) => {
    view.setZones(z);
    if (matchMedia("(max-width: 860px)").matches) $("zones").open = false;
    $("legend").innerHTML = zoneLegend(z.area).filter((e) => e.cm2 >= 5).map((e) =>
      `<div><i style="background:rgb(${e.rgb})"></i>${e.names.join(" ")} <small>${Math.round(e.cm2)} cm²</small></div>`).join("");
  };
  const t0 = performance.now();
  try {
    const w = new Worker(new URL("./zones-worker.js", import.meta.url), { type: "module" });
    w.onmessage = ({ data }) => {
      metrics.zones_ms = data.ms;
      metrics.zones_ready_ms = performance.now() - t0;
      show({ ...data, area: new Map(data.area) });
      w.terminate();
    };
    w.postMessage({ arm: arm.desc, step: 4 });
  } catch {
    show(arm.zones(6)); // no module workers: a coarser map on the main thread
  }
}

// --- sequence tab
function wireSequence(s) {
  $("sadd").addEventListener("click", () => {
    if (!app.pose) { $("snote").textContent = "No status from the arm yet."; return; }
    s.add(app.pose);
  });
  $("srun").addEventListener("click", () => s.play($("sloop").checked));
  $("sexport").addEventListener("click", () => {
    const a = document.createElement("a");
    a.href = URL.createObjectURL(new Blob([s.gcode()], { type: "text/plain" }));
    a.download = "redarm-sequence.gcode";
    a.click();
    URL.revokeObjectURL(a.href);
  });
  const slot = () => Number($("sslot").value);
  const robot = async (what, fn) => {
    try { $("snote").textContent = `${what}…`; await fn(); $("snote").textContent = `${what}: done.`; }
    catch (e) { $("snote").textContent = `${what} failed: ${e.message}`; }
  };
  $("ssave").addEventListener("click", () => {
    if (!cmds.seq || !s.points.length) return;
    if (!confirm(`Saving drives the arm through the ${s.points.length} points and records each into slot ${slot()}. Go?`)) return;
    robot(`Saving to slot ${slot()}`, async () => { for (const l of cmds.saveLines(s.points, slot())) await send(l); });
  });
  $("splay").addEventListener("click", () => cmds.seq && robot(`Playing slot ${slot()}`, () => send(`${cmds.seq.play} S${slot()}`)));
  $("sload").addEventListener("click", () => cmds.seq && cmds.seq.list && robot(`Loading slot ${slot()}`, async () => {
    const r = await send(`${cmds.seq.list} S${slot()}`);
    const pts = r.data.map(parseTokens).filter((t) => ["A", "B", "C", "D"].every((k) => typeof t[k] === "number"));
    if (!pts.length) throw new Error("the robot listed no points");
    s.points = pts.map((t) => ({ A: t.A, B: t.B, C: t.C, D: t.D, Z: t.Z ?? 0, G: t.G ?? 0 }));
    s.persist();
    s.render();
  }));
  for (const id of ["ssave", "splay", "sload"]) $(id).hidden = !cmds.seq;
  $("snote").textContent = cmds.seqNote;
}

function listCommands(proto) {
  const box = $("kcmds");
  if (!proto.ok) { box.textContent = "No command table loaded."; return; }
  for (const c of proto.table.commands) {
    const d = document.createElement("div");
    d.innerHTML = "<code></code> <span></span>";
    d.firstChild.textContent = c.code;
    d.lastChild.textContent = c.summary || "";
    d.title = c.help || "";
    d.firstChild.addEventListener("click", () => { $("kin").value = `${c.code} `; $("kin").focus(); });
    box.appendChild(d);
  }
}

function tabs() {
  for (const b of document.querySelectorAll(".tabs button")) {
    b.addEventListener("click", () => {
      for (const o of document.querySelectorAll(".tabs button")) {
        o.setAttribute("aria-selected", String(o === b));
        $(`tab-${o.dataset.tab}`).hidden = o !== b;
      }
    });
  }
}

async function fetchJson(url) {
  try { const r = await fetch(url, { cache: "no-cache" }); return r.ok ? await r.json() : null; } catch { return null; }
}
