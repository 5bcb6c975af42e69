// Kinematics of the planar 4R arm for the UI (thesis ch. 2): FK, geometric IK by type, zones.
// Mirrors host-tools/redarm/kinematics.py; everything comes from /arm.json, nothing is fixed here.
export const TYPES = ["RR", "RL", "LR", "LL"];
const D = Math.PI / 180;

export class Arm {
  constructor(desc) {
    this.desc = desc;
    this.l = desc.link_mm.map(Number);
    this.min = desc.joints.map((j) => j.min_deg);
    this.max = desc.joints.map((j) => j.max_deg);
    this.words = desc.joints.map((j, i) => j.word || "ABCD"[i]);
    this.names = desc.joints.map((j, i) => j.name || `theta${i + 1}`);
    this.z = desc.z_axis || { min_mm: 0, max_mm: 0 };
    this.reach = this.l[0] + this.l[1] + this.l[2] + this.l[3];
  }

  // Base, joints 2..4 and tool in the plane (mm), for joint angles in degrees.
  points(qDeg) {
    const pts = [[0, 0]];
    let a = 0, x = 0, y = 0;
    for (let i = 0; i < 4; i++) {
      a += (qDeg[i] || 0) * D;
      x += this.l[i] * Math.cos(a);
      y += this.l[i] * Math.sin(a);
      pts.push([x, y]);
    }
    return pts;
  }

  fk(qDeg) {
    const p = this.points(qDeg)[4];
    return { x: p[0], y: p[1], phi: qDeg.reduce((s, v) => s + (v || 0), 0) };
  }

  within(qDeg) {
    return qDeg.every((v, i) => v >= this.min[i] - 1e-9 && v <= this.max[i] + 1e-9);
  }

  // Type by the signs of theta2, theta3; exactly 0 counts as R (docs/code-overview.md).
  static type(qDeg) {
    return (qDeg[1] < 0 ? "L" : "R") + (qDeg[2] < 0 ? "L" : "R");
  }

  // Both elbow solutions with link 3 at psi (deg) for a tool at (x, y) and orientation phi (deg).
  solveAt(x, y, psiDeg, phiDeg) {
    const [l1, l2, l3, l4] = this.l;
    const phi = phiDeg * D, psi = psiDeg * D;
    const wx = x - l4 * Math.cos(phi) - l3 * Math.cos(psi);
    const wy = y - l4 * Math.sin(phi) - l3 * Math.sin(psi);
    const c2 = (wx * wx + wy * wy - l1 * l1 - l2 * l2) / (2 * l1 * l2);
    if (!(c2 >= -1 - 1e-12 && c2 <= 1 + 1e-12)) return [];
    const out = [];
    for (const s of [1, -1]) {
      const t2 = s * Math.acos(Math.max(-1, Math.min(1, c2)));
      const t1 = Math.atan2(wy, wx) - Math.atan2(l2 * Math.sin(t2), l1 + l2 * Math.cos(t2));
      const q = [t1 / D, t2 / D, 0, 0];
      q[0] = wrap(q[0]);
      q[2] = wrap(psiDeg - q[0] - q[1]);
      q[3] = wrap(phiDeg - psiDeg);
      out.push(q);
    }
    return out;
  }

  // The solution nearest to `fromDeg` (least sum |dq|), of `type` when given, with the tool
  // at orientation phi when given (else phi is free and theta4 kept at its current value).
  ik(x, y, { phi = null, type = null, fromDeg = [0, 0, 0, 0], samples = 720 } = {}) {
    let best = null, bestCost = Infinity;
    for (let k = 0; k < samples; k++) {
      const psi = -180 + (360 * k) / samples;
      const ph = phi === null ? psi + (fromDeg[3] || 0) : phi;
      for (const q of this.solveAt(x, y, psi, ph)) {
        if (!this.within(q) || (type && Arm.type(q) !== type)) continue;
        const cost = q.reduce((s, v, i) => s + Math.abs(v - (fromDeg[i] || 0)), 0);
        if (cost < bestCost) { bestCost = cost; best = q; }
      }
    }
    return best;
  }

  // Bit mask of the types that reach (x, y) within the limits (bit i = TYPES[i]); phi free, theta4 = 0.
  typeMask(x, y, samples) {
    let mask = 0;
    for (let k = 0; k < samples && mask !== 15; k++) {
      const psi = -180 + (360 * k) / samples;
      for (const q of this.solveAt(x, y, psi, psi)) {
        if (this.within(q)) mask |= 1 << TYPES.indexOf(Arm.type(q));
      }
    }
    return mask;
  }

  // The zone map (thesis Fig. 2.6): a grid (step in mm) of the types that reach each cell.
  // Forward sampling of the joint box, fine enough that no step moves the tool more than
  // 0.8 of a cell: theta4 = 0 (phi free), and for each (theta2, theta3) the tool point in link
  // 1's frame is rotated by every theta1 from a table, so the inner loop has no trigonometry.
  zones(stepMm = 4) {
    const [l1, l2, l3, l4] = this.l;
    const l34 = l3 + l4, r = l1 + l2 + l34;
    const lo = this.min.map((v) => v * D), hi = this.max.map((v) => v * D);
    const grid = (i, len) => {
      const n = Math.max(2, Math.ceil((hi[i] - lo[i]) / ((0.8 * stepMm) / Math.max(len, 1e-9))) + 1);
      return Float64Array.from({ length: n }, (_, k) => lo[i] + ((hi[i] - lo[i]) * k) / (n - 1));
    };
    const t1 = grid(0, r), t2 = grid(1, l2 + l34), t3 = grid(2, l34);
    const c1 = t1.map(Math.cos), s1 = t1.map(Math.sin);
    const n = Math.ceil((2 * r) / stepMm) + 1;
    const mask = new Uint8Array(n * n);
    const inv = 1 / stepMm;
    const d4ok = lo[3] <= 0 && hi[3] >= 0;
    for (let b = 0; b < t2.length && d4ok; b++) {
      const cb = Math.cos(t2[b]), sb = Math.sin(t2[b]);
      for (let c = 0; c < t3.length; c++) {
        const a23 = t2[b] + t3[c];
        const px = l1 + l2 * cb + l34 * Math.cos(a23), py = l2 * sb + l34 * Math.sin(a23);
        const bit = 1 << ((t2[b] < 0 ? 2 : 0) + (t3[c] < 0 ? 1 : 0));
        for (let a = 0; a < t1.length; a++) {
          const i = Math.round((c1[a] * px - s1[a] * py + r) * inv);
          const j = Math.round((s1[a] * px + c1[a] * py + r) * inv);
          mask[j * n + i] |= bit;
        }
      }
    }
    const area = new Map();
    for (const m of mask) if (m) area.set(m, (area.get(m) || 0) + stepMm * stepMm);
    return { n, step: stepMm, origin: -r, mask, area };
  }
}

export function maskNames(m) {
  return TYPES.filter((_, i) => m & (1 << i));
}

function wrap(deg) {
  let d = ((deg + 180) % 360 + 360) % 360 - 180;
  if (d === -180 && deg > 0) d = 180;
  return d;
}
