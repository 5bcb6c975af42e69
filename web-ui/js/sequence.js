// The sequence editor: poses added from the live status, edited, reordered, run, saved, exported.
const COLS = ["A", "B", "C", "D", "Z", "G"];

export class SequenceEditor {
  constructor(el, { linesFor, run, save, note }) {
    this.el = el;
    this.linesFor = linesFor; // point -> [G-code lines]
    this.run = run; // async (lines, onIndex) -> throws on error
    this.save = save; // async points -> string, or null when the kernel has no stored sequences
    this.note = note;
    this.points = JSON.parse(localStorage.getItem("redarm.sequence") || "[]");
    this.running = -1;
    this.render();
  }

  persist() { localStorage.setItem("redarm.sequence", JSON.stringify(this.points)); }

  add(point) {
    this.points.push(Object.fromEntries(COLS.map((k) => [k, round(point[k] ?? 0)])));
    this.persist();
    this.render();
  }

  move(i, d) {
    const j = i + d;
    if (j < 0 || j >= this.points.length) return;
    [this.points[i], this.points[j]] = [this.points[j], this.points[i]];
    this.persist();
    this.render();
  }

  remove(i) { this.points.splice(i, 1); this.persist(); this.render(); }

  render() {
    const frag = document.createDocumentFragment();
    this.points.forEach((p, i) => {
      const li = document.createElement("li");
      if (i === this.running) li.className = "running";
      for (const k of COLS) {
        const inp = document.createElement("input");
        inp.type = "number";
        inp.step = "0.1";
        inp.value = p[k];
        inp.title = k;
        inp.setAttribute("aria-label", `point ${i + 1} ${k}`);
        inp.addEventListener("change", () => {
          const v = Number(inp.value);
          if (Number.isFinite(v)) { p[k] = v; this.persist(); } else inp.value = p[k];
        });
        const cell = document.createElement("label");
        cell.className = "cell";
        const cap = document.createElement("small");
        cap.textContent = k;
        cell.append(cap, inp);
        li.appendChild(cell);
      }
      const ops = document.createElement("span");
      ops.className = "ops";
      for (const [label, fn, tip] of [["↑", () => this.move(i, -1), "move up"], ["↓", () => this.move(i, 1), "move down"],
        ["✕", () => this.remove(i), "delete"]]) {
        const b = document.createElement("button");
        b.textContent = label;
        b.title = tip;
        b.addEventListener("click", fn);
        ops.appendChild(b);
      }
      li.appendChild(ops);
      frag.appendChild(li);
    });
    const head = this.el.previousElementSibling;
    if (!head || !head.classList.contains("seq-head")) {
      const h = document.createElement("div");
      h.className = "seq-head";
      h.innerHTML = "<span></span>" + COLS.map((k) => `<span>${k}</span>`).join("") + "<span></span>";
      this.el.before(h);
    }
    this.el.replaceChildren(frag);
    if (!this.points.length) this.note.textContent = "Empty: move the arm and press “+ Current pose”.";
  }

  gcode() {
    const out = ["; redarm sequence exported from the web UI", `; ${new Date().toISOString()}`, "M17"];
    this.points.forEach((p, i) => { out.push(`; point ${i + 1}`, ...this.linesFor(p)); });
    out.push("M400");
    return out.join("\n") + "\n";
  }

  async play(loop) {
    if (!this.points.length) return;
    this.stopped = false;
    try {
      do {
        for (let i = 0; i < this.points.length && !this.stopped; i++) {
          this.running = i;
          this.render();
          await this.run(this.linesFor(this.points[i]));
        }
      } while (loop && !this.stopped);
      this.note.textContent = this.stopped ? "Sequence stopped." : "Sequence done.";
    } catch (e) {
      this.note.textContent = `Sequence stopped at point ${this.running + 1}: ${e.message}`;
    } finally {
      this.running = -1;
      this.render();
    }
  }

  halt() { this.stopped = true; }
}

function round(v) { return Math.round(Number(v) * 10) / 10; }
