// The session survives a reload (issue 18, item 3): edit, wait for the save to IndexedDB,
// reload, restore, and the shape (f64, bit for bit) and the scene are back; a damaged
// store gives a clean start and a message. The page warns before closing while edits
// were not exported.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, openEditor } from './harness.mjs';

let server;
before(async () => { server = await startServer(8195); });
after(() => server?.stop());

const ready = (page) => page.waitForFunction(() => window.cactus || window.cactusError, null, { timeout: 90_000 });

test('edit, reload, restore: the shape and the scene come back exactly; a damaged store starts clean', { timeout: 300_000 }, async () => {
  const { page, consoleErrors, close } = await openEditor(server.url, 'webgpu');
  try {
    await page.evaluate(() => window.cactus.loadDemo('bar'));
    assert.equal(await page.evaluate(() => window.cactus.hasUnexportedWork()), false);
    const scene = await page.evaluate(() => window.cactus.scene());
    const beforeEdit = await page.evaluate(() => Array.from(window.cactus.positions64()));
    await page.evaluate((s) => window.cactus.setScene({
      ...s, handles: [{ ...s.handles[0], translation: [0.5, -0.1, 0.2], rotation: { axis: [0, 0, 1], degrees: 25 } }],
    }), scene);
    await page.waitForFunction(() => {
      const s = window.cactus.solverState();
      return s.converged && !s.preparing && s.totalIterations > 1;
    }, null, { timeout: 120_000 });
    assert.equal(await page.evaluate(() => window.cactus.hasUnexportedWork()), true, 'an edit to lose');
    const want = await page.evaluate(() => ({
      pos: Array.from(window.cactus.positions64()), scene: window.cactus.scene(),
    }));
    // The save follows a second of quiet; wait until IndexedDB holds it.
    await page.waitForFunction(() => window.cactusSessionStore.load().then((b) => b !== null && b.length > 1000),
      null, { timeout: 30_000, polling: 200 });
    await page.waitForTimeout(1500);

    await page.reload();
    await ready(page);
    const offer = await page.evaluate(() => window.cactus.restoreOffer());
    assert.equal(offer?.mesh, 'bar', JSON.stringify(offer));
    await page.evaluate(() => window.cactus.answerRestoreOffer(true));
    await page.waitForTimeout(500);
    const got = await page.evaluate(() => ({
      pos: Array.from(window.cactus.positions64()), scene: window.cactus.scene(),
    }));
    assert.equal(got.pos.length, want.pos.length);
    let differ = 0;
    for (let k = 0; k < want.pos.length; k++) if (!Object.is(got.pos[k], want.pos[k])) differ++;
    assert.equal(differ, 0, `${differ} coordinates differ after the restore`);
    assert.deepEqual(got.scene, want.scene);
    // Held: the solver does not move the restored shape.
    await page.waitForTimeout(800);
    const held = await page.evaluate(() => Array.from(window.cactus.positions64()));
    assert.deepEqual(held, want.pos);
    assert.equal(await page.evaluate(() => window.cactus.hasUnexportedWork()), true);
    // The undo history came back too: Ctrl+Z returns the shape before the edit, exactly.
    const [vx, vy, vw, vh] = await page.evaluate(() => window.cactus.stats().viewport);
    await page.mouse.move(vx + vw / 2, vy + vh / 2);
    await page.keyboard.press('Control+z');
    await page.waitForFunction((n) => {
      const p = window.cactus.positions64();
      return p.length === n && window.cactus.solverState().converged;
    }, beforeEdit.length, { timeout: 30_000 });
    await page.waitForTimeout(500);
    const undone = await page.evaluate(() => Array.from(window.cactus.positions64()));
    let undoDiffer = 0;
    for (let k = 0; k < beforeEdit.length; k++) if (!Object.is(undone[k], beforeEdit[k])) undoDiffer++;
    assert.equal(undoDiffer, 0, `${undoDiffer} coordinates differ from the shape before the edit after undo`);

    // A damaged store: garbage in IndexedDB, then a reload.
    await page.evaluate(() => window.cactusSessionStore.save(new Uint8Array([67, 65, 67, 84, 85, 83, 83, 78, 1, 0, 0, 0, 9])));
    await page.reload();
    await ready(page);
    assert.equal(await page.evaluate(() => window.cactus.restoreOffer()), null);
    const messages = await page.evaluate(() => window.cactus.messages());
    assert.ok(messages.some((m) => m.level === 'error' && m.text.startsWith('The saved session was discarded')),
      JSON.stringify(messages));
    assert.equal(await page.evaluate(() => window.cactusSessionStore.load()), null, 'discarded');
    assert.equal(await page.evaluate(() => window.cactus.stats().mesh), 'cactus', 'a clean start');
    const errors = consoleErrors.filter((e) => !e.includes('beforeunload'));
    assert.deepEqual(errors, [], `console errors: ${errors.join('\n')}`);
  } finally {
    await close();
  }
});
