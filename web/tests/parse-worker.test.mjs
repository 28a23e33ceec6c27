// A large mesh dropped on the page is parsed in the parser worker: the page keeps
// drawing (no long main-thread task near the parse's length), a progress bar shows how
// far it is, and the mesh opens with every vertex. The same file through
// `window.cactus.loadMesh` (the scripting API, parsed on the main thread) is the
// baseline of what the page used to feel.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, openEditor, waitFrames } from './harness.mjs';

let server;
before(async () => { server = await startServer(8202); });
after(() => server?.stop());

/** An ASCII OBJ grid of `n` × `n` vertices (about 40 bytes per vertex and face). */
function gridObj(n) {
  const lines = [];
  for (let y = 0; y < n; y++) {
    for (let x = 0; x < n; x++) {
      lines.push(`v ${(x / n).toFixed(6)} ${(y / n).toFixed(6)} ${(0.1 * Math.sin(x / 9) * Math.cos(y / 7)).toFixed(6)}`);
    }
  }
  for (let y = 0; y + 1 < n; y++) {
    for (let x = 0; x + 1 < n; x++) {
      const v = y * n + x + 1;
      lines.push(`f ${v} ${v + 1} ${v + n + 1}`, `f ${v} ${v + n + 1} ${v + n}`);
    }
  }
  return lines.join('\n') + '\n';
}

test('a large dropped mesh parses off the main thread, with a progress bar', { timeout: 300_000 }, async (t) => {
  const { page, consoleErrors, close } = await openEditor(server.url, 'webgl2');
  try {
    // 1 000 000 vertices, 1 996 002 triangles, about 95 MB: a parse long enough to show
    // against the frames SwiftShader draws meanwhile (60-80 ms each).
    const n = 1000;
    const text = gridObj(n);
    await page.evaluate(() => {
      window.__tasks = [];
      window.__progress = [];
      new PerformanceObserver((list) => {
        for (const e of list.getEntries()) window.__tasks.push([e.startTime, e.duration]);
      }).observe({ type: 'longtask', buffered: false });
    });
    const handle = await page.evaluateHandle((content) => {
      const dt = new DataTransfer();
      dt.items.add(new File([content], 'grid.obj', { type: 'text/plain' }));
      return dt;
    }, text);
    const [vx, vy, vw, vh] = await page.evaluate(() => window.cactus.stats().viewport);
    const at = { clientX: vx + vw / 2, clientY: vy + vh / 2 };
    const t0 = Date.now();
    // Progress as the page sees it, sampled every animation frame (the page must draw).
    await page.evaluate(() => {
      window.__dropped = performance.now();
      const sample = () => {
        const p = window.cactus.pendingOpen();
        if (p) window.__progress.push(p.progress);
        if (window.cactus.vertexCount() !== 1000000) requestAnimationFrame(sample);
        else window.__opened = performance.now();
      };
      requestAnimationFrame(sample);
    });
    for (const type of ['dragenter', 'dragover', 'drop']) {
      await page.dispatchEvent('#cactus_canvas', type, { dataTransfer: handle, ...at });
    }
    await page.waitForFunction(() => window.cactus.vertexCount() === 1000000, null, { timeout: 120_000 });
    const dropMs = Date.now() - t0;
    await waitFrames(page, 3);
    // The tasks while the file parsed: from the drop to the task that opened the mesh
    // (that one, the mesh's arrival, is reported apart).
    const { during, arrival, progress } = await page.evaluate(() => {
      const inside = window.__tasks.filter(([s]) => s >= window.__dropped && s < window.__opened);
      const last = inside.length ? inside.reduce((a, b) => (b[0] > a[0] ? b : a)) : [0, 0];
      const before = inside.filter((e) => e !== last).map(([, d]) => d);
      return { during: Math.max(0, ...before), arrival: last[1], progress: window.__progress };
    });
    const longest = during;
    const fractions = progress.filter((f) => f > 0 && f < 1);
    t.diagnostic(`dropped: open after ${dropMs} ms; longest main-thread task while it parsed ${longest.toFixed(0)} ms, the mesh's arrival ${arrival.toFixed(0)} ms; ${progress.length} frames drawn while it parsed, ${fractions.length} with a partial progress bar`);

    // The baseline: the same bytes parsed on the main thread.
    const base = await page.evaluate(async (content) => {
      await window.cactus.loadDemo('bar');
      await new Promise((r) => setTimeout(r, 200));
      const bytes = new TextEncoder().encode(content);
      const t0 = performance.now();
      await window.cactus.loadMesh('grid-main.obj', bytes);
      return { ms: performance.now() - t0 };
    }, text);
    t.diagnostic(`loadMesh (parsed on the main thread): the page blocked ${base.ms.toFixed(0)} ms`);

    assert.ok(progress.length >= 3, `the page drew only ${progress.length} frames while parsing`);
    assert.ok(fractions.length >= 1, `no partial progress was shown: ${progress}`);
    assert.ok(progress.every((f, i) => i === 0 || f >= progress[i - 1]), `progress went back: ${progress}`);
    assert.ok(longest < 0.5 * base.ms, `while the dropped file parsed, a ${longest} ms task ran on the page (the main-thread parse blocks ${base.ms} ms)`);
    assert.deepEqual(consoleErrors, []);
  } finally {
    await close();
  }
});
