// Outside data through window.cactus (issue 18, item 4): every entry point that takes
// data from the page (setScene, loadMesh, loadDemo, projectVertex, answerRestoreOffer)
// called with random, malformed and huge arguments (wrong types, NaN, huge vertex ids,
// megabytes of garbage, a decompression bomb, deeply nested JSON, nothing at all),
// generated from a seed (CACTUS_API_FUZZ_SEED, printed), and a saved session store of
// garbage read at start-up. Every call must succeed or fail with a clear message, never
// trap in the wasm (a Rust panic) or log a console error; afterwards the editor still
// works: a normal scene is set, the worker's solver converges and the page renders it.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { startServer, openEditor, waitFrames, screenshot, pixel, colorDistance, ARTIFACTS } from './harness.mjs';

const SEED = Number(process.env.CACTUS_API_FUZZ_SEED ?? 0x18_04);
const CASES = Number(process.env.CACTUS_API_FUZZ_CASES ?? 240);
const BATCH = 20;

let server;
before(async () => { server = await startServer(8196); });
after(() => server?.stop());

/** What a panic or a trap in the wasm looks like from JavaScript. */
const TRAP = /unreachable|RuntimeError|panicked|recursive use of an object|already (mutably )?borrowed|memory access out of bounds/i;

/**
 * Runs cases `first .. first + count` of the seeded sequence in the page, one entry
 * point call each, and returns what each gave. Self-contained: it runs in the browser.
 */
async function runCases({ seed, first, count }) {
  // mulberry32, seeded per case so that any case can be replayed alone.
  const rng = (s) => () => {
    s |= 0; s = (s + 0x6d2b79f5) | 0;
    let t = Math.imul(s ^ (s >>> 15), 1 | s);
    t = (t + Math.imul(t ^ (t >>> 7), 61 | t)) ^ t;
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
  const api = window.cactus;
  const out = [];
  for (let i = first; i < first + count; i++) {
    const r = rng(seed * 7919 + i);
    const int = (n) => Math.floor(r() * n);
    const pick = (xs) => xs[int(xs.length)];
    const n = api.vertexCount();
    const NUMBERS = [0, 1, -1, -0, 0.5, NaN, Infinity, -Infinity, 1e308, -1e308, 5e-324, 1e-160,
      2 ** 31, 2 ** 32 - 1, 2 ** 32, 2 ** 53, 2 ** 64, Number.MAX_SAFE_INTEGER, n, n - 1, n + 1, 1e20];
    const number = () => (r() < 0.6 ? pick(NUMBERS) : (r() - 0.5) * 10 ** int(12));
    const vertex = () => (r() < 0.97 ? int(Math.max(n, 1)) : pick(NUMBERS));
    const string = () => pick(['', 'x', 'spokes', 'smooth-rotations', 'anderson', 'gradient', '\u0000',
      '\ud800', '💥', 'a'.repeat(int(5) * 1000), '{"static":[0]}']);
    const list = (gen, len) => Array.from({ length: len }, gen);
    // Any value at all, `depth` levels deep at most.
    const anything = (depth) => {
      switch (int(depth > 0 ? 12 : 8)) {
        case 0: return number();
        case 1: return string();
        case 2: return pick([null, undefined, true, false]);
        case 3: return pick([10n, Symbol('s'), () => 1, new Date(0), /re/, new Map([[1, 2]])]);
        case 4: return new Uint8Array(int(64));
        case 5: return list(vertex, int(8));
        case 6: return pick([[], {}, [[]], { static: null }, { handles: {} }]);
        case 7: return pick([NaN, Infinity, -Infinity]);
        case 8: return list(() => anything(depth - 1), int(4));
        default: {
          const o = {};
          for (let k = int(4); k > 0; k--) o[pick(['static', 'handles', 'solver', 'vertices', 'x', ''])] = anything(depth - 1);
          return o;
        }
      }
    };
    const rotation = () => pick([
      { axis: list(number, 3), degrees: number() },
      { quaternion: list(number, 4) },
      { axis: [0, 0, 1], degrees: number() },
      { axis: [0, 0, 0], degrees: 30 },
      { axis: [1e-160, 0, 0], degrees: 90 },
      { axis: [1e200, 1e200, 0], degrees: 45 },
      { quaternion: [1e-170, 0, 0, 1e-170] },
      { axis: [0, 0, 1], degrees: 30, quaternion: [1, 0, 0, 0] },
      anything(1),
    ]);
    // Something shaped like a scene, with random parts wrong.
    const scene = () => {
      const s = {};
      if (r() < 0.8) s.static = r() < 0.1 ? anything(1) : list(vertex, pick([0, 1, 3, 20, 5000]));
      if (r() < 0.8) {
        s.handles = list(() => {
          const h = { vertices: r() < 0.1 ? anything(1) : list(vertex, pick([0, 1, 2, 10])) };
          if (r() < 0.5) h.translation = r() < 0.2 ? anything(1) : list(number, pick([3, 3, 3, 2, 4]));
          if (r() < 0.5) h.rotation = rotation();
          if (r() < 0.3) h.pivot = r() < 0.2 ? anything(1) : list(number, 3);
          if (r() < 0.05) h.extra = 1;
          return h;
        }, pick([0, 1, 1, 2, 3, 40]));
      }
      if (r() < 0.5) {
        const solver = {};
        const fields = {
          energy: () => pick(['spokes', 'spokes-and-rims', 'smooth-rotations', 'SPOKES', 'rims']),
          smoothness: number, tolerance: number, history: number, max_iterations: number,
          weights: () => pick(['cotan', 'cotan-clamped', 'cotan-angle-clamped', 'uniform', 'none']),
          init: () => pick(['rest', 'laplacian', 'random']),
          method: () => pick(['anderson', 'multilevel', 'local-global', 'newton']),
          stop: () => pick(['gradient', 'energy-change', 'never']),
        };
        for (const [k, gen] of Object.entries(fields)) if (r() < 0.3) solver[k] = r() < 0.15 ? anything(1) : gen();
        s.solver = solver;
      }
      if (r() < 0.05) s.unknown = true;
      return s;
    };
    const nested = (depth, wrap) => { let v = 0; for (let k = 0; k < depth; k++) v = wrap(v); return v; };
    const garbage = (len) => { const b = new Uint8Array(len); for (let k = 0; k < len; k += 1) b[k] = int(256); return b; };
    const text = (s) => new TextEncoder().encode(s);
    const meshText = () => {
      const lines = [];
      for (let k = int(12); k > 0; k--) {
        lines.push(pick([
          `v ${number()} ${number()} ${number()}`, `f ${vertex() + 1} ${vertex() + 1} ${vertex() + 1}`,
          `f ${int(5) - 2} ${int(5) - 2} ${int(5) - 2}`, 'f 1 2', 'vt 0 0', 'v 0 0 0', 'v 1 0 0', 'v 0 1 0', 'f 1 2 3',
          'ply', 'format ascii 1.0', 'element vertex 99999999999', 'element face 3', 'property float x',
          'end_header', 'OFF', '3 1 0', 'solid x', 'facet normal 0 0 1', 'outer loop', 'vertex 0 0 0', '#',
        ]));
      }
      return lines.join(pick(['\n', '\r\n', ' ', '\\\n']));
    };
    const gzipped = async (bytes) => new Uint8Array(await new Response(
      new Blob([bytes]).stream().pipeThrough(new CompressionStream('gzip'))).arrayBuffer());

    let entry, args;
    const kind = int(100);
    if (kind < 45) {
      entry = 'setScene';
      const v = int(20);
      if (v === 0) args = [nested(pick([200, 5000]), (x) => ({ handles: [x] }))];
      else if (v === 1) args = [nested(pick([200, 5000]), (x) => [x])];
      else if (v === 2) { const o = scene(); o.self = o; args = [o]; }
      else if (v === 3) args = [{ static: list(() => pick([0, n - 1, 2 ** 32 - 1, 1e20, -1]), 200_000) }];
      else if (v === 4) args = [{ static: list(() => int(Math.max(n, 1)), 300_000) }];
      else if (v === 5) args = [];
      else if (v === 6) args = [anything(3)];
      else if (v === 7) args = [JSON.stringify(scene(), (k, x) => (typeof x === 'bigint' ? Number(x) : x))];
      else args = [scene()];
    } else if (kind < 70) {
      entry = 'loadMesh';
      const name = r() < 0.85 ? pick(['a.obj', 'a.off', 'a.ply', 'a.stl', 'a.obj.gz', 'a.ply.gz', 'noext', '', 'x'.repeat(100_000), '\u0000.stl'])
        : anything(1);
      const v = int(16);
      let bytes;
      if (v === 0) bytes = garbage(pick([0, 1, 83, 84, 1000]));
      else if (v === 1) bytes = garbage(pick([1 << 20, 3 << 20]));
      else if (v === 2) bytes = text(meshText());
      else if (v === 3) bytes = await gzipped(text(meshText()));
      else if (v === 4) { bytes = await gzipped(text(meshText())); bytes[int(bytes.length)] ^= 1 << int(8); }
      else if (v === 5) bytes = new Uint8Array([0x1f, 0x8b, ...garbage(int(40))]);
      else if (v === 6) bytes = text(`ply\nformat binary_little_endian 1.0\nelement vertex ${pick([4, 2 ** 32 - 1, 2 ** 40])}\nproperty float x\nproperty float y\nproperty float z\nelement face ${pick([1, 2 ** 31])}\nproperty list uchar int vertex_indices\nend_header\n`);
      else if (v === 7) { bytes = new Uint8Array(84 + 50); new DataView(bytes.buffer).setUint32(80, pick([1, 2 ** 32 - 1]), true); }
      else if (v === 8) bytes = text(' \n\t'.repeat(int(100_000)));
      else if (v === 9) bytes = list(() => int(300) - 20, int(100));
      else if (v === 10) bytes = anything(1);
      else if (v === 11) bytes = text(`v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 ${pick(['3', '4', '-1', '0', '99999999999', 'nan', '1e400'])}\n`);
      else if (v === 12 || v === 13) {
        // A small valid mesh (a grid of quads, OBJ or OFF, maybe gzipped), with noise.
        const k = 2 + int(30);
        const vs = [], fs = [];
        for (let y = 0; y <= k; y++) for (let x = 0; x <= k; x++) vs.push([x / k, y / k, r() < 0.002 ? number() : 0]);
        for (let y = 0; y < k; y++) for (let x = 0; x < k; x++) fs.push([y * (k + 1) + x, y * (k + 1) + x + 1, (y + 1) * (k + 1) + x + 1, (y + 1) * (k + 1) + x]);
        const obj = r() < 0.5;
        const body = obj
          ? vs.map((p) => `v ${p.join(' ')}`).concat(fs.map((f) => `f ${f.map((i) => i + 1).join(' ')}`)).join('\n')
          : `OFF\n${vs.length} ${fs.length} 0\n${vs.map((p) => p.join(' ')).join('\n')}\n${fs.map((f) => `4 ${f.join(' ')}`).join('\n')}\n`;
        bytes = v === 13 ? await gzipped(text(body)) : text(body);
        args = [`grid${k}.${obj ? 'obj' : 'off'}${v === 13 ? '.gz' : ''}`, bytes];
      }
      else bytes = text(meshText());
      args ??= [name, bytes];
    } else if (kind < 80) {
      entry = 'loadDemo';
      args = [r() < 0.3 ? pick(['cactus', 'bar', 'spiky-plane', 'blob']) : r() < 0.7 ? string() : anything(1)];
    } else if (kind < 94) {
      entry = 'projectVertex';
      args = [r() < 0.5 ? vertex() : anything(1)];
    } else {
      entry = 'answerRestoreOffer';
      args = [anything(1)];
    }
    if (i === first && first === 0) {
      // The decompression bomb, once: 40 MB of one OBJ line, gzipped (~1000:1).
      entry = 'loadMesh';
      args = ['bomb.obj.gz', await gzipped(text('v 0 0 0\n'.repeat(5_000_000)))];
    }

    const describe = (a) => {
      if (a === undefined) return 'undefined';
      if (typeof a === 'bigint') return `${a}n`;
      if (typeof a === 'symbol' || typeof a === 'function') return String(a);
      if (a instanceof Uint8Array) return `Uint8Array(${a.length})`;
      try { const s = JSON.stringify(a); return s === undefined ? String(a) : s.slice(0, 120); } catch (e) { return `<${e.message.slice(0, 40)}>`; }
    };
    const record = { i, entry, args: args.map(describe) };
    try {
      let value = api[entry](...args);
      if (value instanceof Promise) value = await value;
      record.outcome = 'ok';
      if (entry === 'projectVertex' && value !== null) {
        record.valid = Array.isArray(value) && value.length === 2 && value.every(Number.isFinite);
      }
    } catch (e) {
      record.outcome = 'error';
      record.type = e?.constructor?.name ?? typeof e;
      record.message = typeof e === 'string' ? e : String(e?.message ?? e);
    }
    // The editor answers the read-only entry points after every call.
    try {
      api.scene(); api.solverState(); api.stats(); api.messages();
      record.readable = api.positions().length === 3 * api.vertexCount();
    } catch (e) {
      record.readable = false;
      record.readError = String(e?.message ?? e);
    }
    out.push(record);
  }
  return out;
}

/** FNV-1a 64 of `bytes`, little endian, as the session store's checksum. */
function fnv1a(bytes) {
  let h = 0xcbf29ce484222325n;
  for (const b of bytes) h = BigInt.asUintN(64, (h ^ BigInt(b)) * 0x100000001b3n);
  const out = Buffer.alloc(8);
  out.writeBigUInt64LE(h);
  return [...out];
}

/** A store with the real prefix (magic, version 1, length, checksum) around `payload`. */
function store(payload) {
  const len = Buffer.alloc(8);
  len.writeBigUInt64LE(BigInt(payload.length));
  return [...Buffer.from('CACTUSSN'), 1, 0, 0, 0, ...len, ...fnv1a(payload), ...payload];
}

for (const backend of ['webgpu', 'webgl2']) {
  test(`window.cactus under ${backend}: random, malformed and huge arguments give errors, never a panic; the editor still works`, { timeout: 600_000 }, async () => {
    const { page, consoleErrors, close } = await openEditor(server.url, backend);
    console.log(`api fuzz seed ${SEED} (CACTUS_API_FUZZ_SEED), ${CASES} cases`);
    const results = [];
    try {
      // Found by this test: a number or an object where a name is a string reached the
      // wasm allocator through wasm-bindgen's string conversion and trapped ("memory
      // access out of bounds"); `undefined` as a scene failed with "called
      // `Option::unwrap_throw()` on a `None` value".
      const fixed = await page.evaluate(async () => {
        const api = window.cactus;
        const out = [];
        for (const [entry, args] of [
          ['loadDemo', [5]], ['loadDemo', [{}]], ['loadDemo', [true]], ['loadMesh', [{ length: 0 }, new Uint8Array(3)]],
          ['loadMesh', [12, new TextEncoder().encode('v 0 0 0\n')]], ['setScene', [undefined]], ['setScene', [() => 1]],
        ]) {
          try { await api[entry](...args); out.push(`${entry}: no error`); } catch (e) { out.push(`${entry}: ${e?.message ?? e}`); }
        }
        out.push(`still answers: ${api.vertexCount() > 0}`);
        return out;
      });
      assert.deepEqual(fixed, [
        'loadDemo: loadDemo: the demo name must be a string, not a value of type number',
        'loadDemo: loadDemo: the demo name must be a string, not a value of type object',
        'loadDemo: loadDemo: the demo name must be a string, not a value of type boolean',
        'loadMesh: loadMesh: the file name must be a string, not a value of type object',
        'loadMesh: loadMesh: the file name must be a string, not a value of type number',
        'setScene: setScene: the scene must be a JSON object, not undefined, a function or a symbol',
        'setScene: setScene: the scene must be a JSON object, not undefined, a function or a symbol',
        'still answers: true',
      ]);
      for (let first = 0; first < CASES; first += BATCH) {
        const batch = await page.evaluate(runCases, { seed: SEED, first, count: Math.min(BATCH, CASES - first) });
        results.push(...batch);
        for (const r of batch) {
          const what = `case ${r.i}: ${r.entry}(${r.args.join(', ')})`;
          if (r.outcome === 'error') {
            assert.ok(r.message.trim().length > 0, `${what}: an empty error`);
            assert.ok(!TRAP.test(r.message), `${what}: a trap in the wasm: ${r.type}: ${r.message}`);
          }
          assert.equal(r.readable, true, `${what}: the editor no longer answers: ${r.readError}`);
          assert.notEqual(r.valid, false, `${what}: projectVertex gave no finite point`);
        }
        assert.deepEqual(consoleErrors, [], `console errors after case ${first + BATCH - 1}: ${consoleErrors.join('\n')}`);
      }
      const summary = {};
      for (const r of results) {
        const key = `${r.entry} ${r.outcome}`;
        summary[key] = (summary[key] ?? 0) + 1;
      }
      const messages = [...new Set(results.filter((r) => r.message).map((r) => `${r.entry}: ${r.type}: ${r.message.slice(0, 160)}`))];
      writeFileSync(join(ARTIFACTS, `api-fuzz-${backend}.json`), JSON.stringify({ seed: SEED, summary, messages, results }, null, 1));
      console.log(`api fuzz under ${backend}: ${JSON.stringify(summary)}; ${messages.length} distinct errors`);
      for (const entry of ['setScene', 'loadMesh']) {
        assert.ok(summary[`${entry} ok`] > 0 && summary[`${entry} error`] > 0, `${entry}: both outcomes reached: ${JSON.stringify(summary)}`);
      }
      // The bomb was refused as one.
      assert.match(results[0].message ?? '', /bomb\.obj\.gz: .*(expan|ratio|compress)/i, JSON.stringify(results[0]));

      // A damaged saved session, with a good checksum, read at start-up: a clean start.
      // An unedited demo first, which is never saved, so no autosave replaces the store.
      await page.evaluate(() => window.cactus.loadDemo('bar'));
      await waitFrames(page);
      await page.waitForTimeout(500);
      const header = Buffer.from(JSON.stringify({ mesh: 'x', vertices: 2 ** 40, triangles: 1, scene: '{"static":[9]}' }));
      const hlen = Buffer.alloc(4);
      hlen.writeUInt32LE(header.length);
      for (const bytes of [store([...hlen, ...header, 1, 2, 3]), store([255, 255, 255, 255]), [...Buffer.from('CACTUSSN'), 1, 0]]) {
        await page.evaluate((b) => window.cactusSessionStore.save(new Uint8Array(b)), bytes);
        await page.reload();
        await page.waitForFunction(() => window.cactus || window.cactusError, null, { timeout: 90_000 });
        assert.equal(await page.evaluate(() => window.cactusError ?? null), null, 'the editor starts');
        assert.equal(await page.evaluate(() => window.cactus.restoreOffer()), null, 'nothing to restore');
        const m = await page.evaluate(() => window.cactus.messages());
        assert.ok(m.some((x) => x.level === 'error' && /^The saved session was discarded: \S/.test(x.text)), JSON.stringify(m));
      }
      const errors = consoleErrors.filter((e) => !e.includes('beforeunload'));
      assert.deepEqual(errors, [], `console errors: ${errors.join('\n')}`);

      // The editor still works: a normal scene on a demo converges in the worker, and
      // the page draws it.
      await page.evaluate(() => window.cactus.loadDemo('bar'));
      const scene = await page.evaluate(() => window.cactus.scene());
      assert.ok(scene.static.length > 0 && scene.handles.length === 1, JSON.stringify(scene).slice(0, 200));
      const before = (await page.evaluate(() => window.cactus.solverState())).totalIterations;
      await page.evaluate((s) => window.cactus.setScene({
        ...s, handles: [{ ...s.handles[0], translation: [0.3, 0.2, 0], rotation: { axis: [0, 0, 1], degrees: 20 } }],
      }), scene);
      await page.waitForFunction((n) => {
        const s = window.cactus.solverState();
        return s.totalIterations > n && s.converged && !s.preparing;
      }, before, { timeout: 120_000 });
      const state = await page.evaluate(() => window.cactus.solverState());
      assert.equal(state.status, 'converged', JSON.stringify(state));
      assert.equal(state.engine, 'web worker');
      assert.ok(state.gradientNorm <= 1e-3, `relative gradient ${state.gradientNorm}`);
      const pos = await page.evaluate(() => Array.from(window.cactus.positions64()));
      assert.ok(pos.length > 0 && pos.every(Number.isFinite), 'finite positions');
      await waitFrames(page, 3);
      const shot = await screenshot(page, `${backend}-api-fuzz-after`);
      const [vx, vy, vw, vh] = await page.evaluate(() => window.cactus.stats().viewport);
      const bg = pixel(shot, vx + 4, vy + 4);
      let meshPixels = 0;
      for (let y = vy + vh * 0.3; y < vy + vh * 0.7; y += 4) {
        for (let x = vx + vw * 0.3; x < vx + vw * 0.7; x += 4) {
          if (colorDistance(pixel(shot, x, y), bg) > 40) meshPixels += 1;
        }
      }
      assert.ok(meshPixels > 50, `the mesh is drawn (${meshPixels} mesh pixels)`);
      const late = consoleErrors.filter((e) => !e.includes('beforeunload'));
      assert.deepEqual(late, [], `console errors: ${late.join('\n')}`);
    } finally {
      if (results.length > 0 && !results.every((r) => r.readable)) {
        writeFileSync(join(ARTIFACTS, `api-fuzz-${backend}-failed.json`), JSON.stringify(results, null, 1));
      }
      await close();
    }
  });
}
