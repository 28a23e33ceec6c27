// Files in the browser: a mesh dropped on the page opens (both backends); a broken file
// dropped on it leaves the mesh and the edits as they were and says what is wrong.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { startServer, openEditor, waitFrames, screenshot } from './harness.mjs';

let server;
before(async () => { server = await startServer(8194); });
after(() => server?.stop());

// An octahedron: 6 vertices, 8 triangles.
const OCTAHEDRON = `# dropped in a test
v 1 0 0
v -1 0 0
v 0 1 0
v 0 -1 0
v 0 0 1
v 0 0 -1
f 1 3 5
f 3 2 5
f 2 4 5
f 4 1 5
f 3 1 6
f 2 3 6
f 4 2 6
f 1 4 6
`;

/** Drops a file with `name` and text `content` on the editor's canvas, as a user would. */
async function dropFile(page, name, content) {
  const [vx, vy, vw, vh] = await page.evaluate(() => window.cactus.stats().viewport);
  const at = { clientX: vx + vw / 2, clientY: vy + vh / 2 };
  const transfer = await page.evaluateHandle(([name, content]) => {
    const dt = new DataTransfer();
    dt.items.add(new File([content], name, { type: 'text/plain' }));
    return dt;
  }, [name, content]);
  for (const type of ['dragenter', 'dragover', 'drop']) {
    await page.dispatchEvent('#cactus_canvas', type, { dataTransfer: transfer, ...at });
  }
}

for (const backend of ['webgpu', 'webgl2']) {
  test(`drop files on the page under ${backend}`, { timeout: 180_000 }, async () => {
    const { page, consoleErrors, close } = await openEditor(server.url, backend);
    try {
      await page.evaluate(() => window.cactus.loadDemo('bar'));
      await waitFrames(page);

      await dropFile(page, 'octahedron.obj', OCTAHEDRON);
      await page.waitForFunction(() => window.cactus.stats().mesh === 'octahedron.obj', null, { timeout: 30_000 });
      const stats = await page.evaluate(() => window.cactus.stats());
      assert.equal(stats.vertices, 6);
      assert.equal(stats.triangles, 8);
      const p = await page.evaluate(() => Array.from(window.cactus.positions()));
      assert.deepEqual(p.slice(0, 6), [1, 0, 0, -1, 0, 0], 'vertex order as in the file');
      await waitFrames(page);
      await screenshot(page, `${backend}-dropped`);

      // Edits on the dropped mesh survive a broken drop.
      await page.evaluate(() => window.cactus.setScene({ static: [0, 1], handles: [{ vertices: [2] }] }));
      const scene = await page.evaluate(() => window.cactus.scene());
      const errorsBefore = (await page.evaluate(() => window.cactus.messages())).filter((m) => m.level === 'error').length;
      await dropFile(page, 'broken.obj', 'v 0 0 0\nv 1 0 0\nf 1 2 7\n');
      await page.waitForFunction((n) => window.cactus.messages().filter((m) => m.level === 'error').length > n,
        errorsBefore, { timeout: 30_000 });
      const messages = await page.evaluate(() => window.cactus.messages());
      const error = messages.filter((m) => m.level === 'error').at(-1).text;
      assert.match(error, /broken\.obj/, `names the file: ${error}`);
      assert.match(error, /line 3/, `names the line: ${error}`);
      assert.equal(await page.evaluate(() => window.cactus.stats().mesh), 'octahedron.obj', 'the mesh stays');
      assert.deepEqual(await page.evaluate(() => window.cactus.scene()), scene, 'the edits stay');
      assert.deepEqual(consoleErrors, [], `console errors: ${consoleErrors.join('\n')}`);
    } finally {
      await close();
    }
  });
}
