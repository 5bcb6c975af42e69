// Servo health: what @status and the diagnostic lines (M122) carry beyond the pose, one card per servo.
import { POSE_KEYS } from "./status.js";

const GOOD = new Set(["ok", "none", "0", "0x00"]);

export class Health {
  constructor(gridEl, faultsEl, noteEl) {
    this.grid = gridEl;
    this.faults = faultsEl;
    this.note = noteEl;
    this.servos = new Map(); // joint -> tokens of its latest "servo ..." line
    this.groups = new Map(); // "status", "bus", "port wifi", "memory"... -> tokens
  }

  // tokens: KEY:VALUE of one line; line: the raw line (its leading bare words name the group).
  take(tokens, src, line = "") {
    if (src === "@status") {
      const extra = Object.fromEntries(Object.entries(tokens).filter(([k]) => !POSE_KEYS.includes(k)));
      if (!Object.keys(extra).length) return;
      this.groups.set("status", extra);
    } else {
      const words = line.split(/\s+/).filter((w) => w && !w.includes(":"));
      const id = tokens.joint ?? tokens.servo ?? tokens.id;
      if (words[0] === "servo" && id !== undefined) this.servos.set(String(id), tokens);
      else if (Object.keys(tokens).length) this.groups.set(words.join(" ") || src, tokens);
      else return;
    }
    if (!this._timer) this._timer = setTimeout(() => { this._timer = 0; this.render(); }, 250);
  }

  fault(line) {
    const li = document.createElement("li");
    li.className = line.startsWith("@fault") || line.startsWith("@error") ? "error" : "event";
    li.textContent = `${new Date().toLocaleTimeString()}  ${line}`;
    this.faults.prepend(li);
    while (this.faults.childElementCount > 50) this.faults.lastChild.remove();
  }

  render() {
    if (!this.servos.size && !this.groups.size) {
      this.note.textContent = "No servo health yet: read it with the button, or watch the faults below.";
      return;
    }
    this.note.textContent = this.servos.size ? "" : "Per-servo figures come from the diagnostics: press the button.";
    const frag = document.createDocumentFragment();
    for (const [id, t] of [...this.servos.entries()].sort()) frag.appendChild(servoCard(id, t));
    for (const [name, t] of this.groups) frag.appendChild(groupCard(name, t));
    this.grid.replaceChildren(frag);
  }
}

function servoCard(id, t) {
  const volt = t.volt ?? t.V, temp = t.temp ?? t.T ?? t.temp_raw, fault = t.fault ?? t.F;
  const bad = (fault !== undefined && !GOOD.has(String(fault))) || (t.status !== undefined && !GOOD.has(String(t.status)))
    || (typeof volt === "number" && (volt < 6.5 || volt > 10)) || t.seen === 0;
  const rows = [
    ["voltage", volt !== undefined ? `${volt} V` : "–"],
    [t.temp_raw !== undefined && t.temp === undefined ? "temperature (raw)" : "temperature", temp !== undefined ? `${temp}${t.temp !== undefined || t.T !== undefined ? " °C" : ""}` : "–"],
    ["status / detail", `${t.status ?? "–"} / ${t.detail ?? "–"}`],
    ["fault", fault ?? "–"],
  ];
  if (t.seen === 0) rows.push(["answer", "none (not seen on the bus)"]);
  return card(`servo ${id}`, rows, bad, t);
}

function groupCard(name, t) {
  const bad = (t.F !== undefined && !GOOD.has(String(t.F))) || (t.errors > 0) || (t.timeouts > 0) || (t.overruns > 0);
  return card(name, Object.entries(t).map(([k, v]) => [k, String(v)]), bad, t);
}

function card(title, rows, bad, t) {
  const div = document.createElement("div");
  div.className = `servo ${bad ? "bad" : "good"}`;
  const h = document.createElement("h5");
  h.textContent = title;
  div.appendChild(h);
  for (const [k, v] of rows) {
    const r = document.createElement("div");
    r.className = "kv";
    r.innerHTML = "<span></span><b></b>";
    r.firstChild.textContent = k;
    r.lastChild.textContent = v;
    div.appendChild(r);
  }
  div.title = Object.entries(t).map(([k, v]) => `${k}:${v}`).join(" ");
  return div;
}
