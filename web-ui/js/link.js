// The /ws link of docs/websocket.md: reconnect with back-off, app-level ping, seq gaps, roles.
const BACKOFF_MS = [250, 500, 1000, 2000, 4000, 8000];

export class Link extends EventTarget {
  constructor(url) {
    super();
    this.url = url;
    this.ws = null;
    this.state = "connecting"; // connecting | online | offline
    this.role = "observe";
    this.hello = null;
    this.lastSeq = null;
    this.gaps = 0;
    this.attempt = 0;
    this.retryAt = 0;
    this.pingId = 0;
    this.lastPong = 0;
    this.rttMs = null;
    this.connect();
    setInterval(() => this._ping(), 5000);
    // leaving the page (or the back-forward cache keeping it) must free the socket and control
    addEventListener("pagehide", () => { const ws = this.ws; this.ws = null; clearTimeout(this._retry); if (ws) ws.close(1000, "page hidden"); });
    addEventListener("pageshow", (ev) => { if (ev.persisted) this.connect(); });
  }

  emit(type, detail) { this.dispatchEvent(new CustomEvent(type, { detail })); }

  connect() {
    clearTimeout(this._retry);
    this._set("connecting");
    let ws;
    try { ws = new WebSocket(this.url); } catch (e) { this._lost(`cannot open ${this.url}: ${e.message}`); return; }
    this.ws = ws;
    ws.onopen = () => { this.attempt = 0; this.lastPong = performance.now(); };
    ws.onmessage = (ev) => this._frame(ev.data, ev.timeStamp);
    ws.onclose = (ev) => { if (this.ws === ws) this._lost(ev.reason || `closed (${ev.code})`, ev.code); };
    ws.onerror = () => {};
  }

  _set(state, why = "") {
    this.state = state;
    if (state === "online" && this.role === "control") sessionStorage.setItem("redarm.control", "1");
    this.emit("state", { state, why, role: this.role, retryAt: this.retryAt });
  }

  _lost(why, code) {
    this.ws = null;
    this.hello = null;
    const delay = code === 1013 ? 5000 : BACKOFF_MS[Math.min(this.attempt, BACKOFF_MS.length - 1)];
    this.attempt++;
    this.retryAt = Date.now() + delay;
    this._set("offline", why);
    this._retry = setTimeout(() => this.connect(), delay);
  }

  retryNow() { if (this.state === "offline") { this.attempt = 0; this.connect(); } }

  _ping() {
    const ws = this.ws;
    if (!ws || ws.readyState !== 1) return;
    // two missed pongs: the Wi-Fi link is dead even if TCP has not noticed
    if (performance.now() - this.lastPong > 12000) { ws.close(); this._lost("no answer to ping"); return; }
    this._pingT = performance.now();
    this.sendControl({ type: "ping", id: ++this.pingId });
  }

  _frame(data, ts) {
    if (typeof data !== "string") return;
    if (data[0] === "{") {
      let m;
      try { m = JSON.parse(data); } catch { return; }
      this._control(m);
      return;
    }
    const sp = data.indexOf(" ");
    const seq = Number(data.slice(0, sp));
    const line = data.slice(sp + 1);
    if (this.lastSeq !== null && seq !== (this.lastSeq + 1) % 4294967296) {
      const missed = (seq - this.lastSeq - 1 + 4294967296) % 4294967296;
      this.gaps += missed;
      this.emit("gap", { missed, seq });
    }
    this.lastSeq = seq;
    this.emit("line", { line, seq, ts });
  }

  _control(m) {
    this.lastPong = performance.now(); // any frame shows the bridge is alive
    switch (m.type) {
      case "hello":
        this.hello = m;
        this.role = m.role;
        this.lastSeq = m.seq;
        this._set("online");
        this.emit("hello", m);
        if (this.name) this.sendControl({ type: "hello", name: this.name });
        break;
      case "role":
        this.role = m.role;
        // a reloaded page may arrive before the bridge has seen its old socket close: when
        // control is then freed, a page of this tab that had control takes it back
        if (m.controller === null && sessionStorage.getItem("redarm.control") === "1" && !(this.hello && this.hello.pin)) this.take();
        this.emit("role", m);
        this._set(this.state);
        break;
      case "ping": this.sendControl({ type: "pong", id: m.id }); break;
      case "pong":
        if (m.id === this.pingId) { this.rttMs = performance.now() - this._pingT; this.emit("rtt", this.rttMs); }
        break;
      default: this.emit(m.type, m);
    }
  }

  get online() { return this.state === "online"; }
  get controlling() { return this.online && this.role === "control"; }

  sendRaw(frame) {
    if (!this.ws || this.ws.readyState !== 1) return false;
    this.ws.send(frame);
    return true;
  }
  sendControl(obj) { return this.sendRaw(JSON.stringify(obj)); }
  sendLine(line) { return this.sendRaw(line); }
  stop() { return this.sendRaw("!"); }
  take(pin) { return this.sendControl(pin ? { type: "take", pin } : { type: "take" }); }
  release() { sessionStorage.removeItem("redarm.control"); return this.sendControl({ type: "release" }); }
}
