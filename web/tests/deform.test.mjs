// Interactive deformation in the browser, with real mouse events at the points that
// window.cactus gives: paint anchors and a handle on a demo, drag the gizmo, check the
// handle moved by the dragged amount, the free vertices followed and the plot got points.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, openEditor, screenshot, drag, waitFrames } from './harness.mjs';

let server;
before(async () => { server = await startServer(8192); });
after(() => server?.stop());

async function waitConverged(page, timeout = 60_000) {
  await page.waitForFunction(() => {
    const s = window.cactus.solverState();
    return s.converged && !s.preparing;
  }, null, { timeout });
}

/** Visible vertices sorted by coordinate `axis` (0, 1, 2), with their page points. */
async function visibleAlong(page, axis) {
  return page.evaluate((axis) => {
    const pos = window.cactus.positions();
    const out = [];
    for (let i = 0; i < pos.length / 3; i += 3) {
      const p = window.cactus.projectVertex(i);
      if (p) out.push({ i, c: pos[3 * i + axis], p });
    }
    out.sort((a, b) => a.c - b.c);
    return out;
  }, axis);
}

for (const backend of ['webgpu', 'webgl2']) {
  test(`deform under ${backend}: paint anchors and a handle, drag the gizmo`, { timeout: 300_000 }, async () => {
    const { page, consoleErrors, close } = await openEditor(server.url, backend);
    try {
      // The solver runs in a Web Worker, not on the page's main thread.
      assert.equal(await page.evaluate(() => window.cactus.solverState().engine), 'web worker');
      await page.evaluate(() => window.cactus.loadDemo('bar'));
      await page.evaluate(() => window.cactus.setScene({ static: [], handles: [] }));
      await waitFrames(page);
      const [vx, vy, vw, vh] = await page.evaluate(() => window.cactus.stats().viewport);
      // Focus the canvas with a click on empty space (navigate mode: nothing changes).
      await page.mouse.click(vx + 10, vy + vh - 10);

      // The bar's long axis: the one with the largest extent.
      const extent = await page.evaluate(() => {
        const p = window.cactus.positions();
        const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
        for (let i = 0; i < p.length; i++) { lo[i % 3] = Math.min(lo[i % 3], p[i]); hi[i % 3] = Math.max(hi[i % 3], p[i]); }
        return hi.map((h, k) => h - lo[k]);
      });
      const axis = extent.indexOf(Math.max(...extent));
      const along = await visibleAlong(page, axis);
      assert.ok(along.length > 10, `${along.length} visible vertices`);
      // A vertex well inside each end's visible region (not on the silhouette, where a
      // click could miss the surface): the one nearest the region's screen centroid.
      const inner = (group) => {
        const cx = group.reduce((a, v) => a + v.p[0], 0) / group.length;
        const cy = group.reduce((a, v) => a + v.p[1], 0) / group.length;
        return group.reduce((best, v) =>
          Math.hypot(v.p[0] - cx, v.p[1] - cy) < Math.hypot(best.p[0] - cx, best.p[1] - cy) ? v : best);
      };
      const k = Math.max(3, Math.floor(along.length * 0.08));
      const low = inner(along.slice(0, k)), high = inner(along.slice(-k));

      // Static anchors at the low end: a click, then a short brush stroke.
      await page.keyboard.press('1');
      await page.mouse.click(low.p[0], low.p[1]);
      await drag(page, low.p, [low.p[0] + 6, low.p[1] + 6], { steps: 6 });
      // A handle at the high end.
      await page.keyboard.press('2');
      await drag(page, high.p, [high.p[0] - 6, high.p[1] + 6], { steps: 6 });
      await waitFrames(page);
      let scene = await page.evaluate(() => window.cactus.scene());
      assert.ok(scene.static.length >= 1, `static: ${scene.static.length}`);
      assert.equal(scene.handles.length, 1, 'one handle group');
      assert.ok(scene.static.includes(low.i), 'the clicked vertex is static');
      assert.ok(scene.handles[0].vertices.includes(high.i), 'the painted vertex is in the handle');
      await waitConverged(page);
      await screenshot(page, `${backend}-painted`);

      // Drag the gizmo's x arrow by 80 px along its screen direction.
      await page.keyboard.press('q');
      await page.keyboard.press('w');
      await waitFrames(page);
      const g = await page.evaluate(() => window.cactus.gizmoPoints());
      assert.ok(g, 'the active handle has a gizmo');
      const dir = [g.translate.x[0] - g.center[0], g.translate.x[1] - g.center[1]];
      const len = Math.hypot(dir[0], dir[1]);
      assert.ok(len > 10, `x arrow is visible (${len} px)`);
      const unit = [dir[0] / len, dir[1] / len];
      const dragPx = 80;
      const handleVertex = scene.handles[0].vertices[0];
      const before = await page.evaluate((v) => ({
        p: window.cactus.projectVertex(v), pos: Array.from(window.cactus.positions()),
        energy: window.cactus.energyHistory().length,
      }), handleVertex);
      const from = g.translate.x;
      await drag(page, from, [from[0] + unit[0] * dragPx, from[1] + unit[1] * dragPx], { steps: 16 });
      await waitConverged(page);
      await waitFrames(page);
      await screenshot(page, `${backend}-deformed`);

      scene = await page.evaluate(() => window.cactus.scene());
      const t = scene.handles[0].translation;
      assert.ok(Math.abs(t[0]) > 1e-4, `handle translated along x: ${t}`);
      assert.ok(Math.abs(t[1]) < 1e-9 && Math.abs(t[2]) < 1e-9, `only along x: ${t}`);
      // The handle moved on screen by the dragged amount (it follows the pointer).
      const after = await page.evaluate((v) => ({
        p: window.cactus.projectVertex(v), pos: Array.from(window.cactus.positions()),
        energy: window.cactus.energyHistory(),
      }), handleVertex);
      // The handle vertex is in view before and after (projectVertex gives null when it
      // is not): otherwise the drag check cannot be made, and that is a failure.
      assert.ok(before.p, `handle vertex ${handleVertex} projects into the view before the drag`);
      assert.ok(after.p, `handle vertex ${handleVertex} projects into the view after the drag`);
      const moved = Math.hypot(after.p[0] - before.p[0], after.p[1] - before.p[1]);
      assert.ok(Math.abs(moved - dragPx) < dragPx * 0.25, `handle vertex moved ${moved} px for an ${dragPx} px drag`);
      // Free vertices followed.
      const constrained = new Set([...scene.static, ...scene.handles[0].vertices]);
      let freeMoved = 0;
      for (let v = 0; v < before.pos.length / 3; v++) {
        if (constrained.has(v)) continue;
        const d = Math.hypot(after.pos[3 * v] - before.pos[3 * v], after.pos[3 * v + 1] - before.pos[3 * v + 1], after.pos[3 * v + 2] - before.pos[3 * v + 2]);
        if (d > 1e-5) freeMoved++;
      }
      assert.ok(freeMoved > 10, `${freeMoved} free vertices moved`);
      assert.ok(after.energy.length > before.energy + 2, `energy plot got ${after.energy.length - before.energy} points`);
      assert.ok(after.energy.every(Number.isFinite), 'energies are finite');
      // Converged means idle: no solver work and no repaints while nothing changes
      // (reading the counter itself asks for one frame).
      const idleFrom = await page.evaluate(() => window.cactus.stats().gpuFrames);
      await page.waitForTimeout(1500);
      const idleTo = await page.evaluate(() => window.cactus.stats().gpuFrames);
      const idleWhy = await page.evaluate(() => JSON.stringify({
        state: window.cactus.solverState(), messages: window.cactus.messages().slice(-3),
      }));
      assert.ok(idleTo - idleFrom <= 2, `${idleTo - idleFrom} frames drawn while idle: ${idleWhy}`);
      // Converged means the stopping rule held (not the safety limit), with the default
      // accelerated method and its relative gradient within the default tolerance.
      const settled = await page.evaluate(() => window.cactus.solverState());
      assert.equal(settled.converged, true, JSON.stringify(settled));
      assert.equal(settled.status, 'converged');
      assert.equal(settled.capped, false);
      assert.equal(settled.method, 'anderson');
      assert.ok(settled.gradientNorm <= 1e-3, `relative gradient ${settled.gradientNorm}`);

      // Undo brings back the shape from before the drag exactly, through the worker, and
      // the solver holds it (ARAP is path dependent: a re-solve would not).
      const samePositions = async (expected, what) => {
        const now = await page.evaluate(() => Array.from(window.cactus.positions()));
        let differ = 0;
        for (let k = 0; k < now.length; k++) if (now[k] !== expected[k]) differ++;
        assert.equal(differ, 0, `${what}: ${differ} of ${now.length} coordinates differ`);
      };
      await page.keyboard.down('Control');
      await page.keyboard.press('z');
      await page.keyboard.up('Control');
      await waitFrames(page);
      await samePositions(before.pos, 'after undo');
      await page.waitForTimeout(800);
      await samePositions(before.pos, 'held after undo');
      assert.equal((await page.evaluate(() => window.cactus.scene())).handles[0].translation[0], 0);
      assert.equal((await page.evaluate(() => window.cactus.solverState())).status, 'converged');
      await page.keyboard.down('Control');
      await page.keyboard.down('Shift');
      await page.keyboard.press('z');
      await page.keyboard.up('Shift');
      await page.keyboard.up('Control');
      await waitFrames(page);
      await page.waitForTimeout(500);
      await samePositions(after.pos, 'after redo');
      assert.deepEqual(consoleErrors, [], `console errors: ${consoleErrors.join('\n')}`);
    } finally {
      await close();
    }
  });
}

for (const backend of ['webgpu', 'webgl2']) {
  test(`smooth-rotations under ${backend}: the worker solves it, a new smoothness needs no refactorization`, { timeout: 300_000 }, async () => {
    const { page, consoleErrors, close } = await openEditor(server.url, backend);
    try {
      await page.evaluate(() => window.cactus.loadDemo('blob'));
      // The blob demo opens with the smooth-rotations energy at CGAL's default α.
      let state = await page.evaluate(() => window.cactus.solverState());
      assert.equal(state.energy, 'smooth-rotations');
      assert.equal(state.smoothness, 0.02);
      await page.evaluate(() => window.cactus.loadDemo('bar'));
      const scene = await page.evaluate(() => window.cactus.scene());
      const withSolver = (solver) => ({
        ...scene,
        handles: [{ ...scene.handles[0], translation: [0.6, 0.3, 0] }],
        solver: { ...scene.solver, energy: 'smooth-rotations', ...solver },
      });
      // Waits until the solver has run past `before` total iterations and converged.
      const settleAfter = async (before) => {
        await page.waitForFunction((n) => {
          const s = window.cactus.solverState();
          return s.totalIterations > n && s.converged && !s.preparing;
        }, before, { timeout: 120_000 });
      };
      let before = (await page.evaluate(() => window.cactus.solverState())).totalIterations;
      await page.evaluate((s) => window.cactus.setScene(s), withSolver({ smoothness: 0.02 }));
      await settleAfter(before);
      const first = await page.evaluate(() => ({
        state: window.cactus.solverState(), pos: Array.from(window.cactus.positions()),
      }));
      assert.equal(first.state.energy, 'smooth-rotations');
      assert.equal(first.state.engine, 'web worker');
      before = first.state.totalIterations;
      await page.evaluate((s) => window.cactus.setScene(s), withSolver({ smoothness: 0.5 }));
      await settleAfter(before);
      const second = await page.evaluate(() => ({
        state: window.cactus.solverState(), pos: Array.from(window.cactus.positions()),
      }));
      assert.equal(second.state.converged, true, JSON.stringify(second.state));
      // No new factorization: its reported time is the first one's, to the bit.
      assert.equal(second.state.factorMs, first.state.factorMs);
      let moved = 0;
      for (let k = 0; k < first.pos.length; k++) moved = Math.max(moved, Math.abs(first.pos[k] - second.pos[k]));
      assert.ok(moved > 1e-3, `a stiffer bending term changed the shape by ${moved}`);
      assert.ok(second.pos.every(Number.isFinite), 'finite positions');
      assert.deepEqual(consoleErrors, [], `console errors: ${consoleErrors.join('\n')}`);
    } finally {
      await close();
    }
  });
}

for (const backend of ['webgpu', 'webgl2']) {
  test(`every demo's suggested move under ${backend}: settles with no flipped triangle, edge error within its bound`, { timeout: 300_000 }, async () => {
    const { page, consoleErrors, close } = await openEditor(server.url, backend);
    try {
      for (const name of ['cactus', 'bar', 'spiky-plane', 'blob']) {
        await page.evaluate((n) => window.cactus.loadDemo(n), name);
        // The demo's scene at rest first: its setup and first iteration.
        await page.waitForFunction(() => {
          const s = window.cactus.solverState();
          return s.totalIterations > 0 && (s.converged || s.capped) && !s.preparing;
        }, null, { timeout: 120_000 });
        const before = (await page.evaluate(() => window.cactus.solverState())).totalIterations;
        const move = await page.evaluate(() => window.cactus.trySuggestedMove());
        assert.ok(move && move.description, `${name}: a suggested move`);
        await page.waitForFunction((n) => {
          const s = window.cactus.solverState();
          return s.totalIterations > n && (s.converged || s.capped) && !s.preparing && s.flippedTriangles !== null;
        }, before, { timeout: 120_000 });
        const s = await page.evaluate(() => window.cactus.solverState());
        assert.equal(s.status, 'converged', `${name}: ${JSON.stringify(s)}`);
        assert.equal(s.flippedTriangles, 0, `${name}: flipped triangles`);
        assert.ok(s.rmsEdgeError < move.maxRmsEdgeError, `${name}: RMS edge error ${s.rmsEdgeError} (bound ${move.maxRmsEdgeError})`);
        assert.ok(s.rmsEdgeError > 1e-3, `${name}: the move deformed the mesh (${s.rmsEdgeError})`);
      }
      await screenshot(page, `${backend}-suggested-move-blob`);
      assert.deepEqual(consoleErrors, [], `console errors: ${consoleErrors.join('\n')}`);
    } finally {
      await close();
    }
  });
}
