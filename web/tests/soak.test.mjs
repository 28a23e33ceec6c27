// The short soak (2 minutes): real use on the cactus demo (4.7k vertices, so that a
// cycle takes seconds on a 2-core machine; the 20-minute run uses a 41k or 50k mesh) —
// paint strokes, gizmo drags, undo and redo, loads of the bar demo and back — and after
// a warm-up the page's and the solver worker's live wasm heaps and the JS heap stay
// flat, their wasm memories stay within a bound, and the energy history and the
// messages stay within their bounds. The 20-minute run with a report:
// web/bench/soak.mjs.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, openEditor } from './harness.mjs';
import { soak, growth } from './soak.mjs';

let server;
before(async () => { server = await startServer(8197); });
after(() => server?.stop());

const SECONDS = Number(process.env.CACTUS_SOAK_SECONDS || 120);
const MESH = process.env.CACTUS_SOAK_DEMO || 'cactus';
/** Cycles the check needs whatever the machine's speed (a loaded machine runs longer). */
const MIN_CYCLES = 10;
const MAX_SECONDS = 3 * SECONDS;
/**
 * The largest relative growth after the warm-up. A leak shows in the live heaps: the
 * bytes the page's and the worker's wasm allocators hold (`heap_live_bytes`) and the JS
 * heap after a collection. A wasm memory only grows and steps up whenever the allocator
 * needs one more block for a fragmented heap, which can happen late in a run that does
 * not leak (8.5 → 9.6 MB at 116 s of 122 on a loaded CI machine), so the memories are
 * held only to a looser bound: fragmentation that runs away still fails.
 */
const BOUNDS = { page_heap: 0.10, worker_heap: 0.10, js_heap: 0.10, page_wasm: 0.35, worker_wasm: 0.35 };

test(`soak for ${SECONDS} s under webgpu: memory stays flat, collections stay bounded`, { timeout: (MAX_SECONDS + 240) * 1000 }, async (t) => {
  const { page, consoleErrors, close } = await openEditor(server.url, 'webgpu');
  try {
    const samples = await soak(page, { seconds: SECONDS, minCycles: MIN_CYCLES, maxSeconds: MAX_SECONDS, large: MESH });
    const report = JSON.stringify(samples.map((s) => [s.t_s.toFixed(0), s.page_heap, s.worker_heap, s.js_heap, s.page_wasm, s.worker_wasm, s.iteration_ms, s.ui_ms]));
    assert.ok(samples.length > MIN_CYCLES, `only ${samples.length - 1} cycles ran: ${report}`);
    assert.ok(samples.every((s) => s.worker_heap !== null), `the solver worker's memory was read: ${report}`);
    // The warm-up: the first quarter of the cycles (caches, pools and the undo history
    // filling up).
    const warmUp = samples[Math.ceil((samples.length - 1) / 4)].t_s;
    const growths = Object.fromEntries(Object.keys(BOUNDS).map((k) => [k, growth(samples, k, warmUp)]));
    t.diagnostic(`${samples.length - 1} cycles of ${MESH} in ${samples[samples.length - 1].t_s.toFixed(0)} s; growth after ${warmUp.toFixed(0)} s: ${JSON.stringify(growths)}`);
    for (const [key, g] of Object.entries(growths)) {
      assert.ok(g !== null && g < BOUNDS[key], `${key} grew ${(100 * g).toFixed(1)} % after the warm-up (at most ${100 * BOUNDS[key]} %): ${report}`);
    }
    for (const s of samples) {
      assert.ok(s.energy_points <= 20_000, `energy history of ${s.energy_points} points`);
      assert.ok(s.messages <= 200, `${s.messages} messages`);
      assert.ok(Number.isFinite(s.iteration_ms) && Number.isFinite(s.ui_ms), JSON.stringify(s));
    }
    assert.notEqual(samples[samples.length - 1].status, 'failed');
    assert.equal(samples[samples.length - 1].unsettled, 0, `edits that did not settle within 60 s: ${report}`);
    assert.deepEqual(consoleErrors, [], `console errors: ${consoleErrors.join('\n')}`);
  } finally {
    await close();
  }
});
