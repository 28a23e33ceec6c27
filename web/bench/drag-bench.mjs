// Benchmark (not a test): solver iterations per second and the longest main-thread stall
// while the gizmo is dragged on the ~50k-vertex `blob` demo in headless Chromium.
//
//   cargo xtask build-web && node web/bench/drag-bench.mjs [webgpu|webgl2|both] [demo] [query]
//
// `demo` is a demo name or a mesh file (e.g. ../shared/meshes/real/nefertiti_50k.obj).
// `query` is appended to the page URL: `?solver=inline` keeps the solver on the main
// thread (the default runs it in a Web Worker), for comparison.
//
// Prints one JSON line per backend.
import { readFileSync } from 'node:fs';
import { basename } from 'node:path';
import { startServer, openEditor } from '../tests/harness.mjs';

const backends = process.argv[2] && process.argv[2] !== 'both' ? [process.argv[2]] : ['webgpu', 'webgl2'];
const demo = process.argv[3] ?? 'blob';
const query = process.argv[4] ?? '';
const server = await startServer(8193);
try {
  for (const backend of backends) {
    // BENCH_SIZE=WxH picks the window size (default 1280x800).
    const [width, height] = (process.env.BENCH_SIZE ?? '1280x800').split('x').map(Number);
    const { page, close } = await openEditor(server.url + query, backend, { width, height });
    try {
      if (/\.(obj|off|ply|stl)(\.gz)?$/i.test(demo)) {
        const bytes = [...readFileSync(demo)];
        const loadStart = Date.now();
        await page.evaluate(([name, b]) => window.cactus.loadMesh(name, new Uint8Array(b)), [basename(demo), bytes]);
        console.error(`loaded ${basename(demo)} in ${Date.now() - loadStart} ms`);
      } else {
        await page.evaluate((d) => window.cactus.loadDemo(d), demo);
      }
      // Protocol of the solver benchmarks: bottom 10% of the longest axis static, top 10% handle.
      await page.evaluate(() => {
        const p = window.cactus.positions();
        const n = p.length / 3;
        const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
        for (let i = 0; i < p.length; i++) { lo[i % 3] = Math.min(lo[i % 3], p[i]); hi[i % 3] = Math.max(hi[i % 3], p[i]); }
        const ext = hi.map((h, k) => h - lo[k]);
        const a = ext.indexOf(Math.max(...ext));
        const stat = [], handle = [];
        for (let v = 0; v < n; v++) {
          const t = (p[3 * v + a] - lo[a]) / ext[a];
          if (t < 0.1) stat.push(v); else if (t > 0.9) handle.push(v);
        }
        window.cactus.setScene({ static: stat, handles: [{ vertices: handle }] });
      });
      const setupStart = Date.now();
      await page.waitForFunction(() => { const s = window.cactus.solverState(); return s.converged && !s.preparing && s.factorMs > 0; }, null, { timeout: 120_000 });
      const setupMs = Date.now() - setupStart;
      const factorMs = await page.evaluate(() => window.cactus.solverState().factorMs);
      await page.keyboard.press('w');
      await page.waitForTimeout(300);
      // Observe long tasks and frame gaps during the drag.
      await page.evaluate(() => {
        window.__bench = { longest: 0, longTasks: [], frames: [] };
        new PerformanceObserver((list) => {
          for (const e of list.getEntries()) window.__bench.longTasks.push(e.duration);
        }).observe({ type: 'longtask', buffered: false });
        const tick = (t) => { window.__bench.frames.push(t); if (!window.__bench.stop) requestAnimationFrame(tick); };
        requestAnimationFrame(tick);
      });
      const g = await page.evaluate(() => window.cactus.gizmoPoints());
      const e0 = await page.evaluate(() => window.cactus.solverState().totalIterations);
      const t0 = Date.now();
      const from = g.translate.y;
      const dir = [g.translate.y[0] - g.center[0], g.translate.y[1] - g.center[1]];
      const len = Math.hypot(...dir) || 1;
      // The drag, sampling the editor's own CPU time per frame (UI + solver) as it goes.
      const uiMs = [];
      await page.mouse.move(from[0], from[1]);
      await page.waitForTimeout(50);
      await page.mouse.down();
      const steps = 120;
      for (let i = 1; i <= steps; i++) {
        const t = i / steps;
        await page.mouse.move(from[0] + dir[0] / len * 120 * t, from[1] + dir[1] / len * 120 * t);
        await page.waitForTimeout(16);
        uiMs.push(await page.evaluate(() => window.cactus.stats().lastUiMs));
      }
      await page.mouse.up();
      const t1 = Date.now();
      const e1 = await page.evaluate(() => window.cactus.solverState().totalIterations);
      // After mouse-up: until the stopping rule holds (converged) or the safety limit
      // stops the solver (stopped).
      await page.waitForFunction(() => {
        const s = window.cactus.solverState();
        return s.status === 'converged' || s.status === 'stopped' || s.status === 'failed';
      }, null, { timeout: 300_000, polling: 20 });
      const t2 = Date.now();
      const settled = await page.evaluate(() => window.cactus.solverState());
      const r = await page.evaluate(() => {
        window.__bench.stop = true;
        const f = window.__bench.frames;
        let gap = 0;
        for (let i = 1; i < f.length; i++) gap = Math.max(gap, f[i] - f[i - 1]);
        return { longest_task_ms: Math.max(0, ...window.__bench.longTasks), long_tasks: window.__bench.longTasks.length, longest_frame_gap_ms: gap, frames: f.length };
      });
      const stats = await page.evaluate(() => window.cactus.stats());
      const solver = await page.evaluate(() => window.cactus.solverState());
      console.log(JSON.stringify({
        backend, demo, solver: solver.engine, vertices: stats.vertices, setup_to_converged_ms: setupMs, factor_ms: factorMs,
        drag_ms: t1 - t0, iterations_during_drag: e1 - e0,
        method: settled.method, settled_status: settled.status, mouse_up_to_settled_ms: t2 - t1,
        iterations_after_mouse_up: settled.totalIterations - e1, gradient_norm: settled.gradientNorm,
        iterations_per_second: (e1 - e0) / ((t1 - t0) / 1000),
        last_iteration_ms: solver.lastIterationMs,
        ui_frames: stats.uiFrames, gpu_frames: stats.gpuFrames, extra_passes: stats.extraPasses,
        editor_frame_ms_median: uiMs.sort((a, b) => a - b)[Math.floor(uiMs.length / 2)],
        editor_frame_ms_max: uiMs[uiMs.length - 1], ...r,
      }));
    } finally {
      await close();
    }
  }
} finally {
  server.stop();
}
