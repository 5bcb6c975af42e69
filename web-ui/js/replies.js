// Matching the Mega's final replies to the lines sent, in order, across every client's lines.
import { classify } from "./status.js";

export class Replies {
  constructor(link) {
    this.link = link;
    this.pending = []; // lines this page sent, not yet confirmed by a tx echo
    this.inflight = []; // lines the bridge forwarded (from anyone), awaiting ok/error
  }

  // Resolves with {reply, data} on ok; rejects with an Error (code, reply) on error or rejection.
  send(line, timeoutMs = 60000) {
    return new Promise((resolve, reject) => {
      if (!this.link.sendLine(line)) { reject(new Error("not connected")); return; }
      const e = { line, resolve, reject, data: [] };
      e.timer = setTimeout(() => this._fail(e, new Error(`no reply to “${line}” within ${timeoutMs / 1000} s`)), timeoutMs);
      this.pending.push(e);
    });
  }

  _fail(e, err) {
    clearTimeout(e.timer);
    if (e.done) return;
    e.done = true;
    e.reject(err);
  }

  _ok(e, reply) {
    clearTimeout(e.timer);
    if (e.done) return;
    e.done = true;
    e.resolve({ reply, data: e.data });
  }

  onTx(m, myId) {
    if (m.line === "!" || m.line === "?") return;
    let entry = null;
    if (m.client === myId && this.pending.length && this.pending[0].line === m.line) entry = this.pending.shift();
    this.inflight.push({ line: m.line, entry, data: entry ? entry.data : [] });
  }

  onRejected(m) {
    const head = this.pending[0];
    if (head && m.line !== undefined && head.line.startsWith(m.line)) {
      this.pending.shift();
      const err = new Error(`${m.code}: ${m.text}`);
      err.code = m.code;
      this._fail(head, err);
    }
  }

  onMega(line) {
    const kind = classify(line);
    if (kind === "event") return;
    const head = this.inflight[0];
    if (kind === "data") { if (head) head.data.push(line); return; }
    this.inflight.shift();
    if (!head || !head.entry) return;
    if (kind === "ok") this._ok(head.entry, line);
    else {
      const err = new Error(line);
      err.reply = line;
      this._fail(head.entry, err);
    }
  }

  // After '!' or a lost link nothing pending can be trusted to get its reply.
  reset(why) {
    for (const e of [...this.pending, ...this.inflight.map((i) => i.entry).filter(Boolean)]) this._fail(e, new Error(why));
    this.pending = [];
    this.inflight = [];
  }
}
