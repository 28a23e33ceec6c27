// Benchmark (not a test): the first load of the editor as a new user gets it, over a
// throttled connection (Chromium's network emulation), with an empty cache.
//
//   cargo xtask build-web && node web/bench/first-load.mjs [MBIT_PER_S [RUNS [BACKEND]]]
//
// Serves dist/ with `cargo xtask serve --no-build`, then per run opens a fresh headless
// Chromium profile, throttles the network to MBIT_PER_S (default 20) down and up with
// 20 ms latency, and loads the page. Prints, per request, the bytes on the wire (after
// Content-Encoding) and in total, and the time from navigation to the first frame the
// editor drew (`window.cactus.stats().gpuFrames > 0`). BACKEND: webgpu (default) or webgl2.
import { rmSync } from 'node:fs';
import { join } from 'node:path';
import { chromium } from 'playwright-core';
import { ARTIFACTS, BACKEND_FLAGS, BASE_FLAGS, CHROMIUM, startServer } from '../tests/harness.mjs';

const [mbit = '20', runs = '3', backend = 'webgpu'] = process.argv.slice(2);
const server = await startServer(8197);
try {
  const times = [];
  for (let r = 0; r < Number(runs); r++) {
    const userDataDir = join(ARTIFACTS, `profile-first-load-${process.pid}-${r}`);
    const context = await chromium.launchPersistentContext(userDataDir, {
      executablePath: CHROMIUM,
      headless: true,
      args: [...BASE_FLAGS, ...BACKEND_FLAGS[backend], '--window-size=1280,800'],
      viewport: { width: 1280, height: 800 },
    });
    try {
      const page = context.pages()[0] ?? await context.newPage();
      const cdp = await context.newCDPSession(page);
      await cdp.send('Network.enable');
      await cdp.send('Network.setCacheDisabled', { cacheDisabled: true });
      const bytesPerS = (Number(mbit) * 1e6) / 8;
      await cdp.send('Network.emulateNetworkConditions', {
        offline: false, latency: 20, downloadThroughput: bytesPerS, uploadThroughput: bytesPerS,
      });
      const urls = new Map();
      const wire = new Map();
      cdp.on('Network.responseReceived', (e) => {
        urls.set(e.requestId, `${e.response.url.replace(server.url, '/')} ${e.response.headers['content-encoding'] ?? e.response.headers['Content-Encoding'] ?? ''}`.trim());
      });
      cdp.on('Network.loadingFinished', (e) => wire.set(e.requestId, e.encodedDataLength));
      const started = Date.now();
      await page.goto(server.url);
      await page.waitForFunction(
        () => window.cactusError || (window.cactus && window.cactus.stats().gpuFrames > 0),
        null, { timeout: 300_000, polling: 20 });
      const firstFrameMs = Date.now() - started;
      const error = await page.evaluate(() => window.cactusError ?? null);
      if (error) throw new Error(`the editor did not start: ${error}`);
      // Let the worker's requests (if any) finish before counting.
      await page.waitForTimeout(1500);
      let total = 0;
      if (r === 0) console.log(`${mbit} Mbit/s, ${backend}:`);
      for (const [id, bytes] of wire) {
        total += bytes;
        if (r === 0) console.log(`  ${(bytes / 1e6).toFixed(3).padStart(8)} MB  ${urls.get(id) ?? id}`);
      }
      console.log(`run ${r + 1}: ${(total / 1e6).toFixed(2)} MB transferred, first frame after ${(firstFrameMs / 1000).toFixed(2)} s`);
      times.push(firstFrameMs);
    } finally {
      await context.close();
      rmSync(userDataDir, { recursive: true, force: true });
    }
  }
  times.sort((a, b) => a - b);
  console.log(`median time to first frame: ${(times[times.length >> 1] / 1000).toFixed(2)} s`);
} finally {
  server.stop();
}
