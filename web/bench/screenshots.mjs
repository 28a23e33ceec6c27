// The README's editor screenshots, taken in headless Chromium (WebGPU) from the served
// page: a drag of the bar demo's handle and its settle (the status and the plot with the
// drag's span and an earlier edit), a typed rotation (the numeric panel), and the
// standard views of the cactus demo (Shift+1, Shift+3, Shift+7).
//
//   cargo xtask build-web && node web/bench/screenshots.mjs
//
// Writes docs/editor-*.png and copies them to web/artifacts/.
import { copyFileSync, mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { ARTIFACTS, ROOT, drag, openEditor, startServer, waitFrames } from '../tests/harness.mjs';

const docs = join(ROOT, 'docs');
mkdirSync(ARTIFACTS, { recursive: true });
const server = await startServer(8198);
const { page, close } = await openEditor(server.url, 'webgpu', { width: 1280, height: 800 });
const shot = async (name) => {
  await waitFrames(page);
  const file = join(docs, `editor-${name}.png`);
  await page.screenshot({ path: file });
  copyFileSync(file, join(ARTIFACTS, `editor-${name}.png`));
  console.log(`wrote ${file}`);
};
const settled = () => page.waitForFunction(() => {
  const s = window.cactus.solverState();
  return (s.converged || s.capped) && !s.preparing;
}, null, { timeout: 120_000 });
try {
  await page.evaluate(() => window.cactus.loadDemo('bar'));
  await settled();
  const [vx, vy, , vh] = await page.evaluate(() => window.cactus.stats().viewport);
  await page.mouse.click(vx + 10, vy + vh - 10);
  // An earlier edit: a typed-in scene move.
  const scene = await page.evaluate(() => window.cactus.scene());
  await page.evaluate((s) => window.cactus.setScene({
    ...s, handles: [{ ...s.handles[0], translation: [0, 0.25, 0] }],
  }), scene);
  await settled();
  // Then a drag of the gizmo's x arrow.
  const g = await page.evaluate(() => window.cactus.gizmoPoints());
  const dir = [g.translate.x[0] - g.center[0], g.translate.x[1] - g.center[1]];
  const len = Math.hypot(dir[0], dir[1]);
  const to = [g.translate.x[0] + (dir[0] / len) * 120, g.translate.x[1] + (dir[1] / len) * 120];
  await drag(page, g.translate.x, to, { steps: 40 });
  await settled();
  await shot('drag-settled');

  await page.evaluate(() => window.cactus.loadDemo('cactus'));
  await settled();
  await page.mouse.click(vx + 10, vy + vh - 10);
  for (const [key, name] of [['Shift+Digit1', 'front'], ['Shift+Digit3', 'right'], ['Shift+Digit7', 'top']]) {
    await page.keyboard.press(key);
    await shot(`view-${name}`);
  }
} finally {
  await close();
  server.stop();
}
