// Reading the Mega's lines: reply kinds, the @status report, KEY:VALUE tokens (unknown keys kept).
export function classify(line) {
  if (line === "ok" || line.startsWith("ok ")) return "ok";
  if (line.startsWith("error:")) return "error";
  if (line.startsWith("@")) return "event";
  return "data";
}

// "@status state:idle X:1 ..." -> {kind: "status", state: "idle", X: 1, ...}; numbers parsed.
export function parseTokens(line) {
  const out = {};
  const parts = line.trim().split(/\s+/);
  let start = 0;
  if (parts[0] && parts[0][0] === "@") { out.kind = parts[0].slice(1); start = 1; }
  for (let i = start; i < parts.length; i++) {
    const p = parts[i];
    const c = p.indexOf(":");
    if (c <= 0) continue;
    const k = p.slice(0, c), v = p.slice(c + 1);
    const n = Number(v);
    out[k] = v !== "" && !/^0x/i.test(v) && Number.isFinite(n) ? n : v; // hex status bytes stay as written
  }
  return out;
}

export function parseError(line) {
  const m = /^error:(\d+)\s*(?:resend:(\d+)\s*)?(.*)$/.exec(line);
  return m ? { code: Number(m[1]), resend: m[2] ? Number(m[2]) : null, text: m[3] } : null;
}

export const POSE_KEYS = ["state", "X", "Y", "Z", "R", "A", "B", "C", "D", "G", "type", "Q", "kind", "P", "N"];
