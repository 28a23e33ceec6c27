// The editor starts under WebGPU and under WebGL2, shows the demo mesh, and the camera
// orbits, pans and zooms with the mouse.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, openEditor, screenshot, pixel, colorDistance, changedFraction, drag, waitFrames } from './harness.mjs';

let server;
before(async () => { server = await startServer(8191); });
after(() => server?.stop());

for (const backend of ['webgpu', 'webgl2']) {
  test(`editor under ${backend}: ready, mesh visible, orbit/pan/zoom change the picture`, { timeout: 240_000 }, async () => {
    const { page, consoleErrors, close } = await openEditor(server.url, backend);
    try {
      assert.equal(await page.evaluate(() => window.cactus.backend()), backend);
      const stats = await page.evaluate(() => window.cactus.stats());
      assert.ok(stats.vertices > 100, `demo mesh has ${stats.vertices} vertices`);
      assert.equal(await page.evaluate(() => window.cactus.vertexCount()), stats.vertices);
      const [vx, vy, vw, vh] = stats.viewport;
      assert.ok(vw > 300 && vh > 300, `viewport ${stats.viewport}`);
      await waitFrames(page);

      const initial = await screenshot(page, `${backend}-initial`);
      // Background: the top corners of the viewport. Mesh: the centre region differs from it.
      const bg = pixel(initial, vx + 4, vy + 4);
      let meshPixels = 0, total = 0;
      for (let y = vy + vh * 0.35; y < vy + vh * 0.65; y += 4) {
        for (let x = vx + vw * 0.4; x < vx + vw * 0.6; x += 4) {
          total += 1;
          if (colorDistance(pixel(initial, x, y), bg) > 40) meshPixels += 1;
        }
      }
      assert.ok(meshPixels / total > 0.3, `only ${meshPixels}/${total} centre pixels show the mesh`);

      const centre = [vx + vw / 2, vy + vh / 2];
      const viewRect = [vx, vy, vw, vh];

      await drag(page, [centre[0] - 120, centre[1]], [centre[0] + 120, centre[1] + 30]);
      await waitFrames(page);
      const orbited = await screenshot(page, `${backend}-orbited`);
      const orbitChange = changedFraction(initial, orbited, viewRect);
      assert.ok(orbitChange > 0.02, `orbit changed ${orbitChange} of the view`);

      await drag(page, centre, [centre[0] + 100, centre[1] + 60], { button: 'right' });
      await waitFrames(page);
      const panned = await screenshot(page, `${backend}-panned`);
      assert.ok(changedFraction(orbited, panned, viewRect) > 0.02, 'pan changed the picture');

      await page.mouse.move(centre[0], centre[1]);
      for (let i = 0; i < 5; i++) { await page.mouse.wheel(0, -120); await page.waitForTimeout(60); }
      await page.waitForTimeout(500);
      await waitFrames(page);
      const zoomed = await screenshot(page, `${backend}-zoomed`);
      assert.ok(changedFraction(panned, zoomed, viewRect) > 0.02, 'zoom changed the picture');

      assert.deepEqual(consoleErrors, [], `console errors: ${consoleErrors.join('\n')}`);
    } finally {
      await close();
    }
  });
}
