// Decompression bombs in the browser (issue 18): a few MB of gzip that expand to 2 GiB,
// one per format, loaded through window.cactus.loadMesh and one dropped on the page as
// a user would. Each is refused with a clear message, the page's wasm memory grows by
// less than 100 MB over all of them, the page keeps drawing and the mesh that was open
// stays. The native side (peak memory, CPU time per format) is crates/mesh/tests/limits.rs.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { gzipSync } from 'node:zlib';
import { startServer, openEditor, waitFrames } from './harness.mjs';

let server;
before(async () => { server = await startServer(8198); });
after(() => server?.stop());

/** Decompressed size of every bomb. */
const BOMB_BYTES = 2 ** 31;
/** The repeated part of a bomb, compressed once and sent as many gzip members. */
const CHUNK_BYTES = 1 << 20;

/** `prefix`, then `record` repeated up to BOMB_BYTES, as concatenated gzip members
 * (one member compressed once and repeated: a few MB of file). */
function bomb(prefix, record) {
  const chunk = Buffer.alloc(CHUNK_BYTES - (CHUNK_BYTES % record.length));
  for (let o = 0; o < chunk.length; o += record.length) record.copy(chunk, o);
  const member = gzipSync(chunk, { level: 9 });
  const copies = Math.floor((BOMB_BYTES - prefix.length) / chunk.length);
  return Buffer.concat([gzipSync(prefix, { level: 9 }), ...Array(copies).fill(member)]);
}

const f32s = (xs) => Buffer.from(new Float32Array(xs).buffer);
const plyHeader = (encoding, faces) => Buffer.from(
  `ply\nformat ${encoding} 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n` +
  `element face ${faces}\nproperty list uchar int vertex_indices\nend_header\n`);
const triangleRecord = () => { const b = Buffer.alloc(13); b[0] = 3; b.writeInt32LE(0, 1); b.writeInt32LE(1, 5); b.writeInt32LE(2, 9); return b; };
const stlRecord = () => Buffer.concat([f32s([0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0]), Buffer.alloc(2)]);
const stlBinaryPrefix = () => { const b = Buffer.alloc(84, 32); b.write('binary bomb'); b.writeUInt32LE(0xffffffff, 80); return b; };

const BOMBS = {
  'vertices.obj.gz': () => bomb(Buffer.alloc(0), Buffer.from('v 0 0 0\n')),
  'faces.obj.gz': () => bomb(Buffer.from('v 0 0 0\nv 1 0 0\nv 0 1 0\n'), Buffer.from('f 1 2 3\n')),
  'faces.off.gz': () => bomb(Buffer.from('OFF\n3 1000000000 0\n0 0 0\n1 0 0\n0 1 0\n'), Buffer.from('3 0 1 2\n')),
  'ascii.ply.gz': () => bomb(plyHeader('ascii', 1e9), Buffer.from('3 0 1 2\n')),
  'binary.ply.gz': () => bomb(Buffer.concat([plyHeader('binary_little_endian', 1e9), f32s([0, 0, 0, 1, 0, 0, 0, 1, 0])]), triangleRecord()),
  'ascii.stl.gz': () => bomb(Buffer.from('solid bomb\n'), Buffer.from('facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n endloop\nendfacet\n')),
  'binary.stl.gz': () => bomb(stlBinaryPrefix(), stlRecord()),
};

test('decompression bombs of every format are refused with a message, memory bounded, the page drawing', { timeout: 600_000 }, async (t) => {
  const { page, consoleErrors, close } = await openEditor(server.url, 'webgl2');
  try {
    await page.evaluate(() => window.cactus.loadDemo('cactus'));
    await waitFrames(page);
    const before = await page.evaluate(() => ({ wasm: window.cactusWasmBytes(), n: window.cactus.vertexCount() }));
    const lines = [];
    for (const [name, make] of Object.entries(BOMBS)) {
      const bytes = make();
      assert.ok(bytes.length < 8 << 20, `${name} is ${bytes.length} bytes`);
      const outcome = await page.evaluate(async ({ name, bytes }) => {
        const data = Uint8Array.from(atob(bytes), (c) => c.charCodeAt(0));
        const t0 = performance.now();
        try {
          await window.cactus.loadMesh(name, data);
          return { ok: true, ms: performance.now() - t0 };
        } catch (e) {
          return { ok: false, ms: performance.now() - t0, message: String(e && e.message ? e.message : e) };
        }
      }, { name, bytes: bytes.toString('base64') });
      const wasmNow = await page.evaluate(() => window.cactusWasmBytes());
      lines.push(`${name}: ${(bytes.length / 2 ** 20).toFixed(2)} MB, refused in ${outcome.ms.toFixed(0)} ms, page wasm memory +${((wasmNow - before.wasm) / 2 ** 20).toFixed(1)} MB so far: ${outcome.message}`);
      assert.equal(outcome.ok, false, `${name} was loaded`);
      assert.match(outcome.message, /decompression bomb|limit|too many|exceeds|expands/i, `${name}: ${outcome.message}`);
      assert.ok(!/panick|unreachable|RuntimeError/i.test(outcome.message), `${name}: ${outcome.message}`);
      // Loose (a shared machine); the refusal itself takes well under a second natively.
      assert.ok(outcome.ms < 5000, `${name} took ${outcome.ms} ms`);
      // The page keeps drawing, and the mesh that was open stays.
      await waitFrames(page, 2);
      assert.equal(await page.evaluate(() => window.cactus.vertexCount()), before.n);
    }
    // One bomb dropped on the page as a file, as a user would: a message in Messages.
    const dropped = BOMBS['vertices.obj.gz']();
    const dataTransfer = await page.evaluateHandle((b64) => {
      const dt = new DataTransfer();
      const data = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
      dt.items.add(new File([data], 'dropped-bomb.obj.gz'));
      return dt;
    }, dropped.toString('base64'));
    const canvas = await page.$('canvas');
    await canvas.dispatchEvent('dragenter', { dataTransfer });
    await canvas.dispatchEvent('dragover', { dataTransfer });
    await canvas.dispatchEvent('drop', { dataTransfer });
    await page.waitForFunction(() => window.cactus.messages().some((m) => /dropped-bomb/.test(JSON.stringify(m))), null, { timeout: 20_000 });
    const message = await page.evaluate(() => JSON.stringify(window.cactus.messages().filter((m) => /dropped-bomb/.test(JSON.stringify(m)))));
    lines.push(`dropped: ${message}`);
    assert.match(message, /decompression bomb|limit|expands/i, message);
    await waitFrames(page, 2);
    assert.equal(await page.evaluate(() => window.cactus.vertexCount()), before.n);
    const grown = (await page.evaluate(() => window.cactusWasmBytes())) - before.wasm;
    lines.push(`page wasm memory grew ${(grown / 2 ** 20).toFixed(1)} MB over all the bombs`);
    for (const l of lines) t.diagnostic(l);
    assert.ok(grown < 100 << 20, `wasm memory grew ${grown} bytes`);
    assert.deepEqual(consoleErrors, [], `console errors: ${consoleErrors.join('\n')}`);
  } finally {
    await close();
  }
});
