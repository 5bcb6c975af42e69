// The live drawing: workspace zones, the arm from each @status, the target ghost, the tool's trail.
import { TYPES, maskNames } from "./kin.js";

// One colour per type; a zone's colour blends the colours of the types that reach it.
export const TYPE_RGB = { RR: [64, 156, 255], RL: [72, 207, 140], LR: [255, 179, 64], LL: [236, 96, 160] };

export class ArmView {
  constructor(canvas, arm) {
    this.c = canvas;
    this.arm = arm;
    this.q = null;
    this.target = null;
    this.pick = null;
    this.trail = [];
    this.zoneImg = null;
    this.meta = {};
    this.onDrawn = null;
    this.bounds = this._bounds();
    new ResizeObserver(() => this.request()).observe(canvas);
    canvas.addEventListener("pointerdown", (ev) => {
      if (!this.onPick) return;
      const r = canvas.getBoundingClientRect();
      const [x, y] = this.toWorld(ev.clientX - r.left, ev.clientY - r.top);
      this.onPick(x, y);
    });
  }

  _bounds() {
    // sample the joint space once: the box the tool and elbows can reach, plus a margin
    let x0 = 0, x1 = 0, y0 = 0, y1 = 0;
    const s = (i, k) => this.arm.min[i] + ((this.arm.max[i] - this.arm.min[i]) * k) / 12;
    for (let a = 0; a <= 12; a++) for (let b = 0; b <= 12; b++) for (let c = 0; c <= 12; c++) {
      for (const [x, y] of this.arm.points([s(0, a), s(1, b), s(2, c), 0])) {
        x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
      }
    }
    const m = 20;
    return { x0: x0 - m, x1: x1 + m, y0: y0 - m, y1: y1 + m };
  }

  _layout() {
    const dpr = window.devicePixelRatio || 1;
    const w = this.c.clientWidth, h = this.c.clientHeight;
    if (this.c.width !== Math.round(w * dpr) || this.c.height !== Math.round(h * dpr)) {
      this.c.width = Math.round(w * dpr);
      this.c.height = Math.round(h * dpr);
    }
    const b = this.bounds;
    const s = Math.min(w / (b.x1 - b.x0), h / (b.y1 - b.y0));
    this.s = s;
    this.ox = (w - s * (b.x1 - b.x0)) / 2 - s * b.x0;
    this.oy = (h - s * (b.y1 - b.y0)) / 2 + s * b.y1;
    this.dpr = dpr;
  }

  toScreen(x, y) { return [this.ox + this.s * x, this.oy - this.s * y]; }
  toWorld(px, py) { return [(px - this.ox) / this.s, (this.oy - py) / this.s]; }

  setZones(z) {
    // one pixel per cell, drawn scaled under everything; cells on a zone's border are drawn
    // stronger, which outlines each zone like the thesis's Fig. 2.6
    const n = z.n, img = new ImageData(n, n);
    for (let j = 0; j < n; j++) for (let i = 0; i < n; i++) {
      const m = z.mask[j * n + i];
      if (!m) continue;
      const names = maskNames(m);
      const rgb = [0, 1, 2].map((k) => names.reduce((s, t) => s + TYPE_RGB[t][k], 0) / names.length);
      const edge = (i > 0 && z.mask[j * n + i - 1] !== m) || (i < n - 1 && z.mask[j * n + i + 1] !== m)
        || (j > 0 && z.mask[(j - 1) * n + i] !== m) || (j < n - 1 && z.mask[(j + 1) * n + i] !== m);
      const o = ((n - 1 - j) * n + i) * 4;
      img.data.set([rgb[0], rgb[1], rgb[2], edge ? 150 : 62 + 6 * names.length], o);
    }
    const off = document.createElement("canvas");
    off.width = off.height = n;
    off.getContext("2d").putImageData(img, 0, 0);
    this.zoneImg = { off, z };
    this._bgKey = null;
    this.request();
  }

  setPose(q, meta = {}) {
    this.q = q;
    this.meta = meta;
    const p = this.arm.points(q)[4];
    this.trail.push(p);
    if (this.trail.length > 120) this.trail.shift();
    this.request();
  }

  setTarget(q) { this.target = q; this.request(); }
  setMeasured(q) { this.measured = q; }
  setPick(xy) { this.pick = xy; this.request(); }

  request() {
    if (this._raf) return;
    this._raf = requestAnimationFrame(() => { this._raf = 0; this.draw(); });
  }

  draw() {
    this._layout();
    const g = this.c.getContext("2d");
    const w = this.c.clientWidth, h = this.c.clientHeight;
    // grid and zones change only with the size or the zone map: drawn once into a backdrop
    const key = `${this.c.width}x${this.c.height}:${this.zoneImg ? 1 : 0}`;
    if (this._bgKey !== key) {
      this._bgKey = key;
      this._bg = this._bg || document.createElement("canvas");
      this._bg.width = this.c.width;
      this._bg.height = this.c.height;
      const b = this._bg.getContext("2d");
      b.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
      this._grid(b, w, h);
      if (this.zoneImg) {
        const { off, z } = this.zoneImg;
        const [sx, sy] = this.toScreen(z.origin - z.step / 2, z.origin + z.step * (z.n - 0.5));
        b.imageSmoothingEnabled = true;
        b.imageSmoothingQuality = "high";
        b.drawImage(off, sx, sy, z.n * z.step * this.s, z.n * z.step * this.s);
      }
    }
    g.setTransform(1, 0, 0, 1, 0, 0);
    g.clearRect(0, 0, this.c.width, this.c.height);
    g.drawImage(this._bg, 0, 0);
    g.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
    this._trail(g);
    if (this.target) this._arm(g, this.target, true);
    if (this.pick) this._cross(g, this.pick);
    if (this.q) this._arm(g, this.q, false);
    if (this.measured) this._outline(g, this.measured);
    if (this.onDrawn) this.onDrawn(this.meta);
  }

  _grid(g, w, h) {
    g.strokeStyle = "rgba(255,255,255,0.05)";
    g.lineWidth = 1;
    g.font = "10px system-ui, sans-serif";
    g.fillStyle = "rgba(255,255,255,0.35)";
    const step = this.s > 1.2 ? 50 : 100;
    const b = this.bounds;
    for (let x = Math.ceil(b.x0 / step) * step; x <= b.x1; x += step) {
      const [px] = this.toScreen(x, 0);
      g.beginPath(); g.moveTo(px, 0); g.lineTo(px, h); g.stroke();
      if (x % 100 === 0) g.fillText(`${x}`, px + 2, h - 4);
    }
    for (let y = Math.ceil(b.y0 / step) * step; y <= b.y1; y += step) {
      const [, py] = this.toScreen(0, y);
      g.beginPath(); g.moveTo(0, py); g.lineTo(w, py); g.stroke();
      if (y % 100 === 0 && y !== 0) g.fillText(`${y}`, 2, py - 2);
    }
    g.fillText("mm", w - 22, h - 4);
    const [cx, cy] = this.toScreen(0, 0);
    g.strokeStyle = "rgba(255,255,255,0.12)";
    g.setLineDash([4, 6]);
    g.beginPath(); g.arc(cx, cy, this.s * (this.arm.l[0] + this.arm.l[1] + this.arm.l[2]), 0, 2 * Math.PI); g.stroke();
    g.setLineDash([]);
  }

  _trail(g) {
    if (this.trail.length < 2) return;
    g.lineWidth = 2;
    for (let i = 1; i < this.trail.length; i++) {
      const a = this.toScreen(...this.trail[i - 1]), b = this.toScreen(...this.trail[i]);
      g.strokeStyle = `rgba(255,255,255,${(0.35 * i) / this.trail.length})`;
      g.beginPath(); g.moveTo(...a); g.lineTo(...b); g.stroke();
    }
  }

  _cross(g, [x, y]) {
    const [px, py] = this.toScreen(x, y);
    g.strokeStyle = "#ffd166";
    g.lineWidth = 1.5;
    g.beginPath(); g.arc(px, py, 9, 0, 2 * Math.PI);
    g.moveTo(px - 14, py); g.lineTo(px + 14, py); g.moveTo(px, py - 14); g.lineTo(px, py + 14); g.stroke();
  }

  // the servos' own measured angles: a thin line over the commanded arm, visible when they lag
  _outline(g, q) {
    const pts = this.arm.points(q).map(([x, y]) => this.toScreen(x, y));
    g.strokeStyle = "rgba(255,255,255,0.85)";
    g.lineWidth = 1.5;
    g.setLineDash([2, 3]);
    g.beginPath(); g.moveTo(...pts[0]); for (const p of pts.slice(1)) g.lineTo(...p); g.stroke();
    g.setLineDash([]);
  }

  _arm(g, q, ghost) {
    const pts = this.arm.points(q).map(([x, y]) => this.toScreen(x, y));
    const type = (q[1] < 0 ? "L" : "R") + (q[2] < 0 ? "L" : "R");
    const rgb = TYPE_RGB[type] || [200, 200, 200];
    const lw = Math.max(5, this.s * 14);
    g.lineCap = "round";
    g.lineJoin = "round";
    if (ghost) {
      g.setLineDash([6, 6]);
      g.strokeStyle = "rgba(255,209,102,0.8)";
      g.lineWidth = 2;
      g.beginPath(); g.moveTo(...pts[0]); for (const p of pts.slice(1)) g.lineTo(...p); g.stroke();
      g.setLineDash([]);
      return;
    }
    g.fillStyle = "#30363d";
    g.beginPath(); g.arc(...pts[0], lw * 1.3, 0, 2 * Math.PI); g.fill();
    g.strokeStyle = "rgba(0,0,0,0.45)";
    g.lineWidth = lw + 4;
    g.beginPath(); g.moveTo(...pts[0]); for (const p of pts.slice(1)) g.lineTo(...p); g.stroke();
    for (let i = 0; i < 4; i++) {
      if (this.arm.l[i] <= 0) continue;
      const k = 1 - i * 0.12;
      g.strokeStyle = `rgb(${rgb.map((v) => Math.round(v * k)).join(",")})`;
      g.lineWidth = lw * (1 - i * 0.12);
      g.beginPath(); g.moveTo(...pts[i]); g.lineTo(...pts[i + 1]); g.stroke();
    }
    g.fillStyle = "#0d1117";
    g.strokeStyle = "#e6edf3";
    g.lineWidth = 2;
    for (let i = 0; i < 4; i++) {
      g.beginPath(); g.arc(...pts[i], Math.max(4, lw * 0.42), 0, 2 * Math.PI); g.fill(); g.stroke();
    }
    // the tool: a marker with its orientation phi and the gripper's opening
    const phi = q.reduce((s, v) => s + v, 0) * Math.PI / 180;
    const [tx, ty] = pts[4];
    const open = Math.max(0, Math.min(100, this.meta.G ?? 100)) / 100;
    const L = Math.max(12, lw * 1.6), W = Math.max(4, lw * 0.5) * (0.4 + open);
    const dx = Math.cos(phi), dy = -Math.sin(phi);
    g.strokeStyle = "#e6edf3";
    g.lineWidth = 3;
    g.beginPath();
    for (const s of [1, -1]) {
      const bx = tx - dy * W * s, by = ty + dx * W * s;
      g.moveTo(bx, by); g.lineTo(bx + dx * L, by + dy * L);
    }
    g.moveTo(tx - dy * W, ty + dx * W); g.lineTo(tx + dy * W, ty - dx * W);
    g.stroke();
  }
}

export function zoneLegend(area) {
  // the type sets found, largest first, with their area (cm^2) and colour
  return [...area.entries()].sort((a, b) => b[1] - a[1]).map(([m, a]) => {
    const names = maskNames(m);
    const rgb = [0, 1, 2].map((k) => Math.round(names.reduce((s, t) => s + TYPE_RGB[t][k], 0) / names.length));
    return { names, cm2: a / 100, rgb };
  });
}
export { TYPES };
