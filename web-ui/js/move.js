// The Move tab: joint sliders within the limits, speed, the Cartesian target, Z, gripper, motors.
const $ = (id) => document.getElementById(id);

export function buildMovePanel({ arm, cmds, view, send, link }) {
  const sliders = [];
  const box = $("sliders");
  let dragging = -1;
  let motorsOn = false;
  const noteEl = $("cnote");
  const note = (t, bad) => { noteEl.textContent = t || ""; noteEl.classList.toggle("bad", !!bad); };

  arm.names.forEach((name, i) => {
    const row = document.createElement("label");
    row.className = "slider";
    row.innerHTML = `<span>${arm.words[i]} <small>θ${i + 1}</small></span><input type="range" step="0.5"><output>–</output>`;
    const inp = row.querySelector("input"), out = row.querySelector("output");
    inp.min = arm.min[i];
    inp.max = arm.max[i];
    inp.value = 0;
    inp.id = `j${i}`;
    inp.title = `${name}: ${arm.min[i]}° .. ${arm.max[i]}°`;
    inp.addEventListener("pointerdown", () => { dragging = i; });
    inp.addEventListener("input", () => {
      out.textContent = `${Number(inp.value).toFixed(1)}°`;
      view.setTarget(sliders.map((s) => Number(s.inp.value)));
    });
    inp.addEventListener("change", () => {
      dragging = -1;
      targetUntil = performance.now() + 400;
      sliders[i].hold = { value: Number(inp.value), until: performance.now() + 8000 };
      const q = [null, null, null, null];
      q[i] = Number(inp.value);
      go([cmds.jointLine(q, feed())]);
    });
    box.appendChild(row);
    sliders.push({ inp, out, lastSent: null });
  });
  if (!cmds.joint) note("The kernel's G0 has no joint words A..D: the sliders cannot move the arm.", true);

  const feedEl = $("feed");
  if (cmds.feed) {
    $("feed-unit").textContent = cmds.feed.unit ? `${cmds.feed.unit}${/deg\/min/.test(cmds.feed.help || "") ? " (deg/min for joints)" : ""}` : "";
    feedEl.placeholder = "kernel default";
    feedEl.title = cmds.feed.help || "";
  } else feedEl.closest("label").hidden = true;
  const feed = () => (feedEl.value ? Number(feedEl.value) : null);

  async function go(lines) {
    note("");
    try {
      for (const l of lines) await send(l);
    } catch (e) { note(e.message, true); }
  }

  // --- motors
  const mb = $("motors");
  const renderMotors = () => { mb.setAttribute("aria-pressed", String(motorsOn)); mb.textContent = motorsOn ? "Motors on" : "Motors off"; };
  mb.addEventListener("click", async () => {
    const line = cmds.motors(!motorsOn);
    if (!line) { note("The kernel's table has no M17/M18.", true); return; }
    try { await send(line); motorsOn = !motorsOn; renderMotors(); } catch (e) { note(e.message, true); }
  });
  $("clear").addEventListener("click", () => go(["M999"]));
  if (cmds.home) {
    $("home").hidden = false;
    $("home").title = `${cmds.home}: every joint to 0, Z and gripper to their home`;
    $("home").addEventListener("click", () => go([cmds.home]));
  }

  // --- Cartesian
  const num = (id) => { const v = $(id).value; return v === "" ? null : Number(v); };
  view.onPick = (x, y) => {
    if (!link.controlling) return;
    $("cx").value = Math.round(x);
    $("cy").value = Math.round(y);
    preview();
  };
  const preview = () => {
    const x = num("cx"), y = num("cy");
    if (x === null || y === null) return;
    view.setPick([x, y]);
    const from = current || [0, 0, 0, 0];
    const q = arm.ik(x, y, { phi: num("cphi"), type: $("ctype").value || null, fromDeg: from });
    view.setTarget(q);
    $("cnote").textContent = q ? `${q.map((v) => v.toFixed(1)).join("°  ")}°  (${q[1] < 0 ? "L" : "R"}${q[2] < 0 ? "L" : "R"})`
      : "unreachable with these choices";
  };
  for (const id of ["cx", "cy", "cphi", "ctype"]) for (const ev of ["input", "change"]) $(id).addEventListener(ev, preview);
  if (!cmds.cart) $("cgo").disabled = true;
  if (!cmds.line) $("cline").closest("label").hidden = true;
  $("cgo").addEventListener("click", () => {
    const r = cmds.cartLines({ x: num("cx"), y: num("cy"), z: num("cz"), phi: num("cphi"), type: $("ctype").value || null,
      straight: $("cline").checked, fromDeg: current || [0, 0, 0, 0], feed: feed() });
    if (r.error) { note(r.error, true); return; }
    view.setTarget(r.q);
    targetUntil = performance.now() + 400;
    go(r.lines).then(() => r.note && note(r.note));
  });

  // --- Z and gripper
  const z = $("z"), zv = $("zv"), grip = $("grip"), gv = $("gv");
  z.min = arm.z.min_mm;
  z.max = arm.z.max_mm;
  z.value = arm.z.home_mm ?? arm.z.min_mm;
  $("cz").placeholder = `${arm.z.min_mm}..${arm.z.max_mm}`;
  zv.textContent = `${z.value} mm`;
  z.addEventListener("input", () => { zv.textContent = `${z.value} mm`; });
  z.addEventListener("change", () => cmds.z && go([cmds.z.line(Number(z.value))]));
  grip.addEventListener("input", () => { gv.textContent = `${grip.value} %`; });
  grip.addEventListener("change", () => cmds.grip && go([cmds.grip.line(Number(grip.value))]));
  $("gopen").addEventListener("click", () => cmds.grip && go([cmds.grip.line(100)]));
  $("gclose").addEventListener("click", () => cmds.grip && go([cmds.grip.line(0)]));
  const tnote = [];
  if (!cmds.z) { z.disabled = true; tnote.push("no Z command in the kernel's table"); } else tnote.push(`Z by ${cmds.z.via}`);
  if (!cmds.grip) { grip.disabled = $("gopen").disabled = $("gclose").disabled = true; tnote.push("no gripper command in the kernel's table"); }
  else tnote.push(`gripper by ${cmds.grip.via}`);
  $("tnote").textContent = tnote.join("; ") + ".";

  let current = null;
  let targetUntil = 0;
  const pendingTarget = () => performance.now() < targetUntil; // the ghost stays until the move starts
  return {
    note,
    status(t, q) {
      current = q;
      sliders.forEach((s, i) => {
        if (i === dragging) return;
        // after a change the slider keeps the commanded angle until the joint gets there
        if (s.hold && (Math.abs(q[i] - s.hold.value) < 0.5 || performance.now() > s.hold.until || t.state === "stopped" || t.state === "fault")) s.hold = null;
        if (!s.hold) s.inp.value = q[i];
        s.out.textContent = `${q[i].toFixed(1)}°`;
        s.out.classList.toggle("lag", !!s.hold);
      });
      if (typeof t.Z === "number" && document.activeElement !== z) { z.value = t.Z; zv.textContent = `${t.Z.toFixed(1)} mm`; }
      if (typeof t.G === "number" && document.activeElement !== grip) { grip.value = t.G; gv.textContent = `${Math.round(t.G)} %`; }
      // docs/protocol.md: idle = torque free; holding and moving = motors on
      if (t.state === "idle" || t.state === "holding" || t.state === "moving") {
        const on = t.state !== "idle";
        if (on !== motorsOn) { motorsOn = on; renderMotors(); }
      }
      if (["idle", "holding", "stopped", "fault"].includes(t.state) && dragging < 0 && !pendingTarget()) view.setTarget(null);
    },
  };
}
