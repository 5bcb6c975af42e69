// Computes the zone map off the main thread, so a phone's UI never freezes while it is made.
import { Arm } from "./kin.js";

onmessage = ({ data }) => {
  const t0 = performance.now();
  const z = new Arm(data.arm).zones(data.step);
  postMessage({ n: z.n, step: z.step, origin: z.origin, mask: z.mask, area: [...z.area.entries()], ms: performance.now() - t0 },
    [z.mask.buffer]);
};
