// The kernel's command table (/protocol.json): what the UI may send, found by meaning, never hard-coded.
export class Protocol {
  constructor(table) {
    this.table = table;
    this.ok = !!(table && Array.isArray(table.commands));
    this.byCode = new Map();
    if (this.ok) for (const c of table.commands) this.byCode.set(String(c.code).toUpperCase(), c);
    this.errors = new Map((table && table.errors || []).map((e) => [Number(e.code), e]));
  }

  static async load(url = "/protocol.json") {
    try {
      const r = await fetch(url, { cache: "no-cache" });
      if (!r.ok) return new Protocol(null);
      return new Protocol(await r.json());
    } catch {
      return new Protocol(null);
    }
  }

  has(code) { return this.byCode.has(code.toUpperCase()); }
  get(code) { return this.byCode.get(code.toUpperCase()) || null; }

  word(code, letter) {
    const c = this.get(code);
    return c && (c.words || []).find((w) => w.letter === letter) || null;
  }

  // The commands whose summary or help matches `re` (e.g. /sequence/i), in table order.
  find(re) {
    if (!this.ok) return [];
    return this.table.commands.filter((c) => re.test(`${c.summary || ""} ${c.help || ""}`));
  }

  // The word of `code` whose help matches `re` (e.g. the solution-type word of G0).
  findWord(code, re) {
    const c = this.get(code);
    return c && (c.words || []).find((w) => re.test(`${w.help || ""} ${w.unit || ""} ${w.type || ""}`)) || null;
  }

  errorText(code) {
    const e = this.errors.get(Number(code));
    return e ? `${e.name}: ${e.text}` : null;
  }

  get lineMax() { return (this.table && this.table.line_max) || 96; }
}
