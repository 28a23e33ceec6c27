// Benchmark (not a test): the solver's wasm32 build in headless Chromium, the browser
// the editor runs in, with the protocol of `cactus bench` (bottom 10% static, top 10%
// handle rotated 30° and moved): the `iterate` example of crates/arap, built for
// wasm32-wasip1, runs on the page's thread through a small WASI shim (wasi-lite.js).
//
//   cargo build --release -p cactus-arap --example iterate --target wasm32-wasip1
//   node web/bench/solver-bench.mjs MESH [ITERATIONS [ROUNDS]]
//
// Prints the program's own line (setup, median ms per iteration, final energy) once per
// round; compare with the native `target/release/examples/iterate MESH ITERATIONS`.
import { readFileSync, mkdtempSync, rmSync } from 'node:fs';
import { createServer } from 'node:http';
import { tmpdir } from 'node:os';
import { basename, dirname, extname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const here = dirname(fileURLToPath(import.meta.url));
const root = join(here, '..', '..');
const [mesh, iterations = '30', rounds = '1'] = process.argv.slice(2);
if (!mesh) {
  console.error('usage: node web/bench/solver-bench.mjs MESH [ITERATIONS [ROUNDS]]');
  process.exit(2);
}
const targetDir = process.env.CARGO_TARGET_DIR ?? join(root, 'target');
const program = join(targetDir, 'wasm32-wasip1', 'release', 'examples', 'iterate.wasm');
const meshName = `mesh${mesh.endsWith('.gz') ? extname(mesh.slice(0, -3)) + '.gz' : extname(mesh)}`;
const routes = {
  '/': ['text/html', '<!doctype html><title>solver bench</title>'],
  '/wasi-lite.js': ['text/javascript', readFileSync(join(here, 'wasi-lite.js'))],
  '/iterate.wasm': ['application/wasm', readFileSync(program)],
  [`/${meshName}`]: ['application/octet-stream', readFileSync(mesh)],
};
const server = createServer((req, res) => {
  const route = routes[req.url];
  if (!route) { res.writeHead(404).end(); return; }
  res.writeHead(200, { 'content-type': route[0] }).end(route[1]);
}).listen(0, '127.0.0.1');
await new Promise((resolve) => server.once('listening', resolve));
const url = `http://127.0.0.1:${server.address().port}/`;

const userDataDir = mkdtempSync(join(tmpdir(), 'cactus-solver-bench-'));
const context = await chromium.launchPersistentContext(userDataDir, {
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  // Optimised code from the first call, as `node --no-liftoff` for the Node runs.
  args: ['--no-sandbox', '--no-first-run', '--disable-background-networking',
         '--disable-component-update', '--disable-sync', '--js-flags=--no-liftoff'],
  timeout: 60_000,
});
try {
  const page = context.pages()[0] ?? await context.newPage();
  await page.goto(url);
  console.log(`chromium ${context.browser()?.version() ?? ''} ${basename(mesh)}`.trim());
  for (let r = 0; r < Number(rounds); r++) {
    const result = await page.evaluate(async ([meshName, iterations]) => {
      const { runWasi } = await import('/wasi-lite.js');
      const [wasm, meshBytes] = await Promise.all(
        ['/iterate.wasm', `/${meshName}`].map((p) => fetch(p).then((x) => x.arrayBuffer())));
      return runWasi(new Uint8Array(wasm), ['iterate', `/${meshName}`, iterations],
                     { [meshName]: new Uint8Array(meshBytes) });
    }, [meshName, iterations]);
    if (result.exitCode !== 0) {
      console.error(result.stderr);
      process.exitCode = 1;
      break;
    }
    process.stdout.write(result.stdout);
  }
} finally {
  await context.close();
  server.close();
  rmSync(userDataDir, { recursive: true, force: true });
}
