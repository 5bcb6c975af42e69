// Servo health: whatever the status and diagnostic lines carry beyond the pose (errors, voltage, temperature).
import { POSE_KEYS } from "./status.js";

const LABELS = { V: "voltage V", T: "temperature °C", E: "error bits", err: "errors", fault: "fault",
  F: "latched fault", temp: "temperature °C", volt: "voltage V", load: "load", W: "Wi-Fi link",
  MA: "measured θ1 °", MB: "measured θ2 °", MC: "measured θ3 °", MD: "measured θ4 °" };

export class Health {
  constructor(gridEl, faultsEl, noteEl) {
    this.grid = gridEl;
    this.faults = faultsEl;
    this.note = noteEl;
    this.values = new Map(); // key -> {v, src, t}
    this._dirty = false;
  }

  // Keys from @status (not the pose) and KEY:VALUE tokens of diagnostic lines.
  take(tokens, src) {
    // a diagnostic line about one servo ("servo:2 V:7.4 T:31") files its keys under that servo
    const id = tokens.servo ?? tokens.id ?? tokens.ID;
    for (let [k, v] of Object.entries(tokens)) {
      if (POSE_KEYS.includes(k) || k === "servo" || k === "id" || k === "ID") continue;
      if (id !== undefined && src !== "@status") k = `${k}${id}`;
      this.values.set(k, { v, src, t: Date.now() });
      this._dirty = true;
    }
    if (this._dirty && !this._timer) this._timer = setTimeout(() => { this._timer = 0; this.render(); }, 250);
  }

  fault(line) {
    const li = document.createElement("li");
    li.className = line.startsWith("@fault") ? "error" : "event";
    li.textContent = `${new Date().toLocaleTimeString()}  ${line}`;
    this.faults.prepend(li);
    while (this.faults.childElementCount > 50) this.faults.lastChild.remove();
  }

  render() {
    this._dirty = false;
    if (!this.values.size) {
      this.note.textContent = "The status reports carry no servo health keys yet; read them with the button, or watch the faults below.";
      return;
    }
    this.note.textContent = "Keys the kernel reports beyond the pose, as they arrive.";
    const frag = document.createDocumentFragment();
    for (const [k, { v, src }] of [...this.values.entries()].sort()) {
      const base = k.replace(/\d+$/, "");
      const idx = k.slice(base.length);
      const div = document.createElement("div");
      const bad = badValue(base, v);
      div.className = `servo ${bad ? "bad" : bad === false ? "good" : ""}`;
      div.innerHTML = "<h5></h5><div class=v></div>";
      div.firstChild.textContent = `${LABELS[base] || base}${idx ? ` · servo ${idx}` : ""}`;
      div.lastChild.textContent = String(v);
      div.title = `${k} from ${src}`;
      frag.appendChild(div);
    }
    this.grid.replaceChildren(frag);
  }
}

function badValue(base, v) {
  if (base === "F") return !(v === "none" || v === 0);
  if (["E", "err", "fault"].includes(base)) return !(v === 0 || v === "0" || v === "0x00" || v === "none" || v === "");
  if ((base === "T" || base === "temp") && typeof v === "number") return v > 70;
  if ((base === "V" || base === "volt") && typeof v === "number") return v < 6.5 || v > 10;
  return null;
}
