// From the kernel's command table to the lines the UI sends; every choice is looked up, none assumed.
import { TYPES } from "./kin.js";

const fmt = (v) => String(Math.round(Number(v) * 100) / 100);

export class Commands {
  constructor(proto, arm) {
    this.p = proto;
    this.arm = arm;
    const g0 = (l) => !!proto.word("G0", l);
    this.joint = proto.has("G0") && arm.words.every(g0);
    this.cart = proto.has("G0") && g0("X") && g0("Y");
    this.line = proto.has("G1") && !!proto.word("G1", "X");
    this.feed = proto.word("G0", "F");
    this.phiWord = g0("R") ? "R" : null;
    this.typeWord = this._typeWord();
    this.z = this._z();
    this.grip = this._grip();
    this._sequences();
  }

  has(code) { return this.p.has(code); }

  _typeWord() {
    const w = this.p.findWord("G0", /solution type|\btype\b|RR|elbow/i);
    if (w && !"XYZRABCDF".includes(w.letter)) return w;
    return null;
  }

  // The tool's Z: a G0 word, else an FT90M channel of M280 whose help names the Z stage.
  _z() {
    if (this.p.word("G0", "Z")) return { line: (mm) => `G0 Z${fmt(mm)}`, via: "G0 Z" };
    const ch = this._m280Channel(/\bz\b|lift|stage/i);
    return ch ? { line: (mm) => `M280 P${ch.index} S${fmt(mm)}`, via: `M280 P${ch.index}` } : null;
  }

  // The gripper: an FT90M channel of M280 whose help names it (continuous %), else a gripper command.
  _grip() {
    const ch = this._m280Channel(/grip/i);
    if (ch) return { line: (pct) => `M280 P${ch.index} S${fmt(pct)}`, via: `M280 P${ch.index}`, unit: "%" };
    const c = this.p.find(/gripper/i).find((c) => /open|close|position/i.test(c.summary || "") && (c.words || []).length);
    if (c) {
      const w = (c.words || []).find((w) => w.unit === "%") || c.words[0];
      return { line: (pct) => `${c.code} ${w.letter}${fmt(pct)}`, via: `${c.code} ${w.letter}`, unit: w.unit || "" };
    }
    return null;
  }

  _m280Channel(re) {
    const c = this.p.get("M280");
    if (!c) return null;
    const text = [c.help, c.summary, ...(c.words || []).map((w) => w.help)].join(" ");
    const m = new RegExp(`(\\d)\\s*(?:=|:|is|for|->)?\\s*(?:the\\s+)?(?:${re.source})`, "i").exec(text)
      || new RegExp(`(?:${re.source})[^0-9]{0,20}(\\d)`, "i").exec(text);
    return m ? { index: Number(m[1]) } : null;
  }

  motors(on) { return on ? (this.has("M17") ? "M17" : null) : (this.has("M18") ? "M18" : null); }

  // G0 is rapid (each joint at its M203 limit); a speed given by the user means G1 at F.
  jointLine(q, feed) {
    const slow = feed && this.feed && this.p.word("G1", "A") && this.p.word("G1", "F");
    const parts = [slow ? "G1" : "G0"];
    q.forEach((v, i) => { if (v !== null && v !== undefined) parts.push(`${this.arm.words[i]}${fmt(v)}`); });
    if (feed && this.feed) parts.push(`F${fmt(feed)}`);
    return parts.join(" ");
  }

  // A Cartesian move; with a type the kernel cannot be told, the UI solves the IK itself.
  cartLines({ x, y, z, phi, type, straight, fromDeg, feed }) {
    const code = straight && this.line ? "G1" : "G0";
    const f = feed && this.feed ? ` F${fmt(feed)}` : "";
    const zPart = z !== null && this.p.word(code, "Z") ? ` Z${fmt(z)}` : "";
    if (type && !this.typeWord) {
      const q = this.arm.ik(x, y, { phi, type, fromDeg });
      if (!q) return { error: `no ${type} solution reaches (${fmt(x)}, ${fmt(y)})${phi !== null ? ` with φ ${fmt(phi)}°` : ""} within the limits` };
      return { lines: [this.jointLine(q, feed), ...(z !== null && this.z ? [this.z.line(z)] : [])], q,
        note: `The kernel's G0 has no solution-type word: the UI solved the ${type} IK and sends a joint move.` };
    }
    let line = `${code} X${fmt(x)} Y${fmt(y)}${zPart}`;
    if (phi !== null && this.phiWord) line += ` R${fmt(phi)}`;
    if (type && this.typeWord) {
      const tw = this.typeWord;
      line += ` ${tw.letter}${/int|index/i.test(tw.type || "") ? TYPES.indexOf(type) : type}`;
    }
    const q = this.arm.ik(x, y, { phi, type, fromDeg });
    return { lines: [line + f, ...(z !== null && !zPart && this.z ? [this.z.line(z)] : [])], q,
      note: q ? "" : "The UI's own IK finds no solution: expect the kernel to refuse it." };
  }

  pointLines(p) {
    const out = [this.jointLine([p.A, p.B, p.C, p.D])];
    if (this.z && p.Z !== undefined && p.Z !== null) out.push(this.z.line(p.Z));
    if (this.grip && p.G !== undefined && p.G !== null) out.push(this.grip.line(p.G));
    return out;
  }

  // Stored sequences (docs/protocol.md): record appends the *current* pose, so saving a
  // sequence from the editor drives the arm through its points while recording each one.
  _sequences() {
    const rec = this.p.find(/record.*sequence/i)[0], list = this.p.find(/list sequences/i)[0];
    const play = this.p.find(/play a sequence/i)[0], clear = this.p.find(/clear sequences/i)[0];
    this.seq = rec && play && clear ? { rec: rec.code, list: list && list.code, play: play.code, clear: clear.code } : null;
    this.diag = (this.p.find(/diagnos/i)[0] || {}).code || null;
    this.home = this.has("G28") ? "G28" : null;
    if (!this.p.ok) this.seqNote = "No command table: run and export work; saving to the robot needs the kernel's stored-sequence commands.";
    else if (!this.seq) this.seqNote = "The kernel's table has no stored-sequence commands: run and export work, saving to the robot does not.";
    else this.seqNote = `Slots 0..7 on the robot: save (${this.seq.clear}, then each point moved to and recorded with ${this.seq.rec}), play (${this.seq.play}), load (${this.seq.list}).`;
  }

  saveLines(points, slot) {
    const out = [`${this.seq.clear} S${slot}`];
    for (const p of points) out.push(...this.pointLines(p), ...(this.has("M400") ? ["M400"] : []), `${this.seq.rec} S${slot}`);
    return out;
  }
}
