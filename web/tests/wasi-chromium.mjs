// Runs a wasm32-wasip1 program inside a page of headless Chromium (the browser the editor
// runs in), through the WASI shim of wasi-lite.js, with files held in memory. Used by the
// solver's browser test and by web/bench/solver-bench.mjs.
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { createServer } from 'node:http';
import { tmpdir } from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { BASE_FLAGS, CHROMIUM } from './harness.mjs';

const here = dirname(fileURLToPath(import.meta.url));

/**
 * Opens Chromium on a blank page of a local server that serves the program and the
 * files. Returns `{ version, run(args), close() }`; `run` resolves to the program's
 * `{ exitCode, stdout, stderr }`. `files` maps names (as the program opens them under
 * "/") to their bytes. Optimised code from the first call (`--no-liftoff`), as for the
 * Node runs.
 */
export async function openWasiPage(programBytes, files) {
  const routes = new Map([
    ['/', ['text/html', '<!doctype html><title>wasi</title>']],
    ['/wasi-lite.js', ['text/javascript', readFileSync(join(here, 'wasi-lite.js'))]],
    ['/program.wasm', ['application/wasm', programBytes]],
    ...Object.entries(files).map(([name, bytes]) => [`/files/${name}`, ['application/octet-stream', bytes]]),
  ]);
  const server = createServer((req, res) => {
    const route = routes.get(req.url);
    if (!route) { res.writeHead(404).end(); return; }
    res.writeHead(200, { 'content-type': route[0] }).end(route[1]);
  }).listen(0, '127.0.0.1');
  await new Promise((resolve) => server.once('listening', resolve));
  const userDataDir = mkdtempSync(join(tmpdir(), 'cactus-wasi-'));
  let context;
  try {
    context = await chromium.launchPersistentContext(userDataDir, {
      executablePath: CHROMIUM,
      headless: true,
      args: [...BASE_FLAGS, '--js-flags=--no-liftoff'],
      timeout: 60_000,
    });
  } catch (e) {
    server.close();
    rmSync(userDataDir, { recursive: true, force: true });
    throw e;
  }
  const page = context.pages()[0] ?? await context.newPage();
  await page.goto(`http://127.0.0.1:${server.address().port}/`);
  const names = Object.keys(files);
  return {
    version: context.browser()?.version() ?? 'chromium',
    run: (args) => page.evaluate(async ([args, names]) => {
      const { runWasi } = await import('/wasi-lite.js');
      const get = (p) => fetch(p).then((r) => r.arrayBuffer()).then((b) => new Uint8Array(b));
      const program = await get('/program.wasm');
      const files = {};
      for (const name of names) files[name] = await get(`/files/${name}`);
      return runWasi(program, args, files);
    }, [args, names]),
    close: async () => {
      await context.close();
      server.close();
      rmSync(userDataDir, { recursive: true, force: true });
    },
  };
}
