// Benchmark (not a test): main-thread long tasks while the view is orbited with no
// solver work at all (no anchors), on the `blob` demo. The floor that rendering and
// compositing alone put under web/bench/drag-bench.mjs's numbers.
//
//   cargo xtask build-web && node web/bench/orbit-bench.mjs
import { startServer, openEditor } from '../tests/harness.mjs';
const server = await startServer(8201);
for (const backend of ['webgl2', 'webgpu']) {
  const { page, close } = await openEditor(server.url, backend);
  try {
    await page.evaluate(() => window.cactus.loadDemo('blob'));
    await page.evaluate(() => window.cactus.setScene({ static: [], handles: [] }));
    await page.waitForTimeout(1000);
    const [vx, vy, vw, vh] = await page.evaluate(() => window.cactus.stats().viewport);
    await page.evaluate(() => { window.__lt = []; new PerformanceObserver((l) => { for (const e of l.getEntries()) window.__lt.push(Math.round(e.duration)); }).observe({ type: 'longtask' }); });
    const x0 = vx + 20, y0 = vy + vh - 20;
    await page.mouse.move(x0, y0); await page.mouse.down();
    for (let i = 1; i <= 60; i++) { await page.mouse.move(x0 + i * 3, y0 - i); await page.waitForTimeout(16); }
    await page.mouse.up();
    const lt = await page.evaluate(() => window.__lt);
    console.log(JSON.stringify({ backend, what: 'orbit, no solver work', long_tasks: lt.length, longest: Math.max(0, ...lt), median: lt.sort((a,b)=>a-b)[lt.length>>1] ?? 0 }));
  } finally { await close(); }
}
server.stop();
