// The console: raw lines in and out, replies, errors and events told apart, gaps marked, history.
import { classify, parseError } from "./status.js";

const MAX_ROWS = 600;

export class Console {
  constructor({ log, form, input, showStatus, quiet, clear, gaps }, protocol) {
    this.el = log;
    this.protocol = protocol;
    this.showStatus = showStatus;
    this.quiet = quiet;
    this.gapsEl = gaps;
    this.history = JSON.parse(localStorage.getItem("redarm.history") || "[]");
    this.hpos = this.history.length;
    this.onSend = null;
    form.addEventListener("submit", (ev) => {
      ev.preventDefault();
      const line = input.value.trim();
      if (!line) return;
      if (this.onSend) this.onSend(line);
      this.history = this.history.filter((h) => h !== line).concat(line).slice(-100);
      localStorage.setItem("redarm.history", JSON.stringify(this.history));
      this.hpos = this.history.length;
      input.value = "";
    });
    input.addEventListener("keydown", (ev) => {
      if (ev.key !== "ArrowUp" && ev.key !== "ArrowDown") return;
      ev.preventDefault();
      this.hpos = Math.max(0, Math.min(this.history.length, this.hpos + (ev.key === "ArrowUp" ? -1 : 1)));
      input.value = this.history[this.hpos] || "";
    });
    clear.addEventListener("click", () => { this.el.textContent = ""; });
    const refilter = () => this.el.classList.toggle("quiet", quiet.checked);
    quiet.addEventListener("change", refilter);
  }

  add(cls, text, title) {
    if (cls === "status" && !this.showStatus.checked) return;
    if (this.quiet.checked && !["error", "event", "gap", "bridge"].includes(cls)) return;
    const stick = this.el.scrollTop + this.el.clientHeight >= this.el.scrollHeight - 20;
    const d = document.createElement("div");
    d.className = cls;
    d.textContent = text;
    if (title) d.title = title;
    this.el.appendChild(d);
    while (this.el.childElementCount > MAX_ROWS) this.el.firstChild.remove();
    if (stick) this.el.scrollTop = this.el.scrollHeight;
  }

  mega(line) {
    let cls = classify(line);
    if (cls === "event" && line.startsWith("@status")) cls = "status";
    let title;
    if (cls === "error") {
      const e = parseError(line);
      title = e && this.protocol.errorText(e.code) || undefined;
    }
    this.add(cls, line, title);
  }

  tx(line, who) { this.add("tx", who ? `[client ${who}] ${line}` : line); }
  bridge(text) { this.add("bridge", text); }
  gap(missed, total) {
    this.add("gap", `${missed} line${missed > 1 ? "s" : ""} missing here`);
    this.gapsEl.textContent = `${total} lines lost in transit`;
  }
}
