// The soak run of issue 18: scripted real use for MINUTES (default 20) in headless
// Chromium (see web/tests/soak.mjs for the cycle), then a report: the memory curve (the
// page's and the solver worker's live wasm heaps and wasm memories, the JS heap after a
// forced collection),
// their growth over the run after the first 5 minutes (or the first quarter), and the
// solver's ms per iteration and the UI frame time at the start and at the end.
//
//   cargo xtask build-web && node web/bench/soak.mjs [MINUTES] [webgpu|webgl2] [MESH]
//
// MESH (a file; default the blob demo, 41k vertices) is the large mesh; the bar demo is
// the second one. Writes web/artifacts/soak.json.
import { readFileSync, writeFileSync } from 'node:fs';
import { basename, join } from 'node:path';
import { startServer, openEditor, ARTIFACTS } from '../tests/harness.mjs';
import { soak, growth } from '../tests/soak.mjs';

const minutes = Number(process.argv[2] || 20);
const backend = process.argv[3] || 'webgpu';
const meshPath = process.argv[4];
const large = meshPath ? { name: basename(meshPath), bytes: readFileSync(meshPath) } : 'blob';
const server = await startServer(8297);
const { page, consoleErrors, close } = await openEditor(server.url, backend);
const mb = (b) => (b === null ? '-' : (b / 2 ** 20).toFixed(1));
console.log('t_s     page_heap_MB  worker_heap_MB  page_wasm_MB  worker_wasm_MB  js_heap_MB  iteration_ms  ui_ms  energy_points  messages');
let lastPrinted = -Infinity;
try {
  const samples = await soak(page, {
    seconds: minutes * 60,
    large,
    log: (s) => {
      if (s.t_s - lastPrinted >= 30) {
        lastPrinted = s.t_s;
        console.log(`${s.t_s.toFixed(0).padEnd(8)}${mb(s.page_heap).padEnd(14)}${mb(s.worker_heap).padEnd(16)}${mb(s.page_wasm).padEnd(14)}${mb(s.worker_wasm).padEnd(16)}${mb(s.js_heap).padEnd(12)}${String(s.iteration_ms?.toFixed(2)).padEnd(14)}${String(s.ui_ms?.toFixed(2)).padEnd(7)}${String(s.energy_points).padEnd(15)}${s.messages}`);
      }
    },
  });
  const warm = Math.min(300, minutes * 60 / 4);
  const median = (xs) => { const v = xs.filter(Number.isFinite).sort((a, b) => a - b); return v[Math.floor(v.length / 2)]; };
  // Medians over the first window after the warm-up and the last window (every sample
  // is one iteration's time and one frame's, which vary with what the cycle was doing).
  const span = Math.min(300, minutes * 60 / 4);
  const end_s = samples[samples.length - 1].t_s;
  const head = samples.filter((s) => s.t_s >= warm && s.t_s < warm + span);
  const tail = samples.filter((s) => s.t_s > end_s - span);
  const report = {
    minutes, backend, mesh: meshPath ?? 'blob demo', cycles: samples.length - 1, warm_up_s: warm,
    unsettled_edits: samples[samples.length - 1].unsettled ?? 0,
    growth_after_warm_up: {
      page_heap: growth(samples, 'page_heap', warm),
      worker_heap: growth(samples, 'worker_heap', warm),
      page_wasm: growth(samples, 'page_wasm', warm),
      worker_wasm: growth(samples, 'worker_wasm', warm),
      js_heap: growth(samples, 'js_heap', warm),
    },
    iteration_ms: { start: median(head.map((s) => s.iteration_ms)), end: median(tail.map((s) => s.iteration_ms)) },
    ui_ms: { start: median(head.map((s) => s.ui_ms)), end: median(tail.map((s) => s.ui_ms)) },
    console_errors: consoleErrors,
    samples,
  };
  writeFileSync(join(ARTIFACTS, 'soak.json'), JSON.stringify(report, null, 1));
  console.log(JSON.stringify({ ...report, samples: undefined }, null, 1));
} finally {
  await close();
  server.stop();
}
