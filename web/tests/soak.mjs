// The soak run shared by web/tests/soak.test.mjs (2 minutes in CI) and
// web/bench/soak.mjs (20 minutes, reported): scripted real use of the editor on a large
// mesh (paint strokes, gizmo drags, undo and redo, loads of a second mesh and back) with
// a sample of the memory and the speed after every cycle.
import { drag, waitFrames } from './harness.mjs';

/** Waits until the solver has settled (converged or stopped) on the current edit, or
 * `timeout` ms have passed (a user goes on working then too); returns whether it did. */
export async function waitSettled(page, timeout = 60_000) {
  try {
    await page.waitForFunction(() => {
      const s = window.cactus.solverState();
      return !s.preparing && (s.converged || s.capped || s.status === 'failed');
    }, null, { timeout });
    return true;
  } catch (e) {
    if (e && e.name === 'TimeoutError') return false;
    throw e;
  }
}

/** A small seeded RNG (xorshift32), so that every run makes the same moves. */
function rng(seed) {
  let x = seed >>> 0 || 1;
  return () => {
    x ^= x << 13; x >>>= 0;
    x ^= x >>> 17;
    x ^= x << 5; x >>>= 0;
    return x / 2 ** 32;
  };
}

/** Memory and speed now: the page's and the solver worker's wasm memory (bytes; a
 * high-water mark) and their live wasm heaps (bytes allocated and not freed), the
 * page's JS heap after a forced garbage collection (bytes), the solver's last
 * milliseconds per iteration, the UI's last frame time, and the bounded collections. */
export async function sample(page, cdp, t0) {
  await cdp.send('HeapProfiler.collectGarbage');
  const { usedSize } = await cdp.send('Runtime.getHeapUsage');
  const workers = page.workers();
  let workerWasm = null;
  let workerHeap = null;
  for (const w of workers) {
    const bytes = await w.evaluate(() => (self.cactusHeapBytes
      ? [self.cactusWasmBytes(), self.cactusHeapBytes()] : null)).catch(() => null);
    if (bytes !== null) [workerWasm, workerHeap] = bytes;
  }
  const s = await page.evaluate(() => ({
    wasm: window.cactusWasmBytes(),
    heap: window.cactusHeapBytes(),
    state: window.cactus.solverState(),
    stats: window.cactus.stats(),
    energies: window.cactus.energyHistory().length,
    messages: window.cactus.messages().length,
  }));
  return {
    t_s: (Date.now() - t0) / 1000,
    js_heap: usedSize,
    page_wasm: s.wasm,
    worker_wasm: workerWasm,
    page_heap: s.heap,
    worker_heap: workerHeap,
    iteration_ms: s.state.lastIterationMs,
    ui_ms: s.stats.lastUiMs,
    energy_points: s.energies,
    messages: s.messages,
    status: s.state.status,
  };
}

/** A vertex that projects into the view, picked at random among `tries` candidates
 * (the one nearest the view's centre, so that a click lands on the surface). */
async function visibleVertex(page, random, tries = 200) {
  const n = await page.evaluate(() => window.cactus.vertexCount());
  const candidates = Array.from({ length: tries }, () => Math.floor(random() * n));
  return page.evaluate((cands) => {
    const [vx, vy, vw, vh] = window.cactus.stats().viewport;
    const c = [vx + vw / 2, vy + vh / 2];
    let best = null;
    for (const i of cands) {
      const p = window.cactus.projectVertex(i);
      if (!p) continue;
      const d = Math.hypot(p[0] - c[0], p[1] - c[1]);
      if (!best || d < best.d) best = { i, p, d };
    }
    return best;
  }, candidates);
}

async function chord(page, keys) {
  for (const k of keys.slice(0, -1)) await page.keyboard.down(k);
  await page.keyboard.press(keys[keys.length - 1]);
  for (const k of keys.slice(0, -1).reverse()) await page.keyboard.up(k);
}

/** Opens the large mesh: `large` is a demo name or `{ name, bytes }` (a mesh file). */
async function openLarge(page, large) {
  if (typeof large === 'string') {
    await page.evaluate((name) => window.cactus.loadDemo(name), large);
  } else {
    await page.evaluate(({ name, bytes }) => window.cactus.loadMesh(name, new Uint8Array(bytes)),
      { name: large.name, bytes: Array.from(large.bytes) });
    // A file comes without a scene: anchor the lowest and move the highest tenth.
    await page.evaluate(() => {
      const p = window.cactus.positions();
      const n = p.length / 3;
      const ys = Array.from({ length: n }, (_, i) => [p[3 * i + 1], i]).sort((a, b) => a[0] - b[0]);
      const k = Math.max(1, Math.floor(n / 10));
      window.cactus.setScene({
        static: ys.slice(0, k).map((x) => x[1]).sort((a, b) => a - b),
        handles: [{ vertices: ys.slice(-k).map((x) => x[1]).sort((a, b) => a - b) }],
      });
    });
  }
  await waitFrames(page);
  await waitSettled(page);
}

/**
 * Runs cycles of real use for `seconds` (and at least `minCycles` cycles, but never
 * past `maxSeconds`), sampling after each: a paint stroke (static or
 * handle), a gizmo drag along an arrow, two undos and one redo, and every third cycle a
 * load of `second` (a demo) and back to `large`. Returns the samples.
 */
export async function soak(page, { seconds, minCycles = 0, maxSeconds = Infinity, large = 'blob', second = 'bar', seed = 7, log = () => {} }) {
  const cdp = await page.context().newCDPSession(page);
  const random = rng(seed);
  const t0 = Date.now();
  await openLarge(page, large);
  const [vx, vy, , vh] = await page.evaluate(() => window.cactus.stats().viewport);
  await page.mouse.click(vx + 10, vy + vh - 10);
  const samples = [await sample(page, cdp, t0)];
  log(samples[0]);
  let cycle = 0;
  let unsettled = 0;
  const settle = async () => { if (!(await waitSettled(page))) unsettled++; };
  const elapsed = () => (Date.now() - t0) / 1000;
  while ((elapsed() < seconds || cycle < minCycles) && elapsed() < maxSeconds) {
    cycle++;
    // Paint: a short stroke of static anchors (1) or of the handle (2), then navigate.
    const v = await visibleVertex(page, random);
    if (v) {
      await page.keyboard.press(random() < 0.5 ? '1' : '2');
      await drag(page, v.p, [v.p[0] + 8, v.p[1] + 4], { steps: 4 });
      await page.keyboard.press('q');
      await settle();
    }
    // Drag the gizmo's translate arrow, back and forth on alternate cycles.
    await page.keyboard.press('w');
    await waitFrames(page, 2);
    const g = await page.evaluate(() => window.cactus.gizmoPoints());
    if (g) {
      const axis = ['x', 'y', 'z'][cycle % 3];
      const tip = g.translate[axis];
      const dir = [tip[0] - g.center[0], tip[1] - g.center[1]];
      const len = Math.hypot(dir[0], dir[1]);
      if (len > 10) {
        const sign = cycle % 2 ? 1 : -1;
        const px = 30 + 30 * random();
        await drag(page, tip, [tip[0] + sign * px * dir[0] / len, tip[1] + sign * px * dir[1] / len], { steps: 12 });
        await settle();
      }
    }
    // Undo twice, redo once.
    await chord(page, ['Control', 'z']);
    await chord(page, ['Control', 'z']);
    await chord(page, ['Control', 'Shift', 'z']);
    await waitFrames(page, 2);
    await settle();
    if (cycle % 3 === 0) {
      await page.evaluate((name) => window.cactus.loadDemo(name), second);
      await waitFrames(page, 2);
      await settle();
      await openLarge(page, large);
    }
    const s = await sample(page, cdp, t0);
    s.cycle = cycle;
    s.unsettled = unsettled;
    samples.push(s);
    log(s);
  }
  await cdp.detach();
  return samples;
}

/** Relative growth of `key` after `from_s` seconds: the largest value after it over the
 * largest of the first `window` samples at or after it. A cycle loads the second mesh
 * every third time, so the live heaps go up and down with a period of three samples:
 * the window holds one whole period, and memory that only grows shows its growth
 * exactly. */
export function growth(samples, key, from_s, window = 3) {
  const after = samples.filter((s) => s.t_s >= from_s && s[key] !== null);
  if (after.length <= window) return null;
  const base = Math.max(...after.slice(0, window).map((s) => s[key]));
  const top = Math.max(...after.map((s) => s[key]));
  return (top - base) / base;
}
