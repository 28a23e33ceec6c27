// The first load as a new user gets it, over a 20 Mbit/s connection (Chromium's network
// emulation) with an empty cache: the module comes brotli-compressed and under 2 MB in
// all, a progress bar counts the download, and the solver's worker uses the page's
// module instead of downloading it again.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { rmSync } from 'node:fs';
import { join } from 'node:path';
import { chromium } from 'playwright-core';
import { ARTIFACTS, BACKEND_FLAGS, BASE_FLAGS, CHROMIUM, startServer } from './harness.mjs';

let server;
before(async () => { server = await startServer(8194); });
after(() => server?.stop());

test('first load at 20 Mbit/s: under 2 MB brotli, a moving progress bar, one module download', { timeout: 240_000 }, async () => {
  const userDataDir = join(ARTIFACTS, `profile-first-load-${process.pid}`);
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: CHROMIUM,
    headless: true,
    args: [...BASE_FLAGS, ...BACKEND_FLAGS.webgpu, '--window-size=1280,800'],
    viewport: { width: 1280, height: 800 },
  });
  try {
    const page = context.pages()[0] ?? await context.newPage();
    const errors = [];
    page.on('pageerror', (err) => errors.push(String(err)));
    const cdp = await context.newCDPSession(page);
    await cdp.send('Network.enable');
    await cdp.send('Network.setCacheDisabled', { cacheDisabled: true });
    const bytesPerS = 20e6 / 8;
    await cdp.send('Network.emulateNetworkConditions', {
      offline: false, latency: 20, downloadThroughput: bytesPerS, uploadThroughput: bytesPerS,
    });
    const onWire = new Map();
    const encodings = new Map();
    cdp.on('Network.responseReceived', (e) => {
      const h = Object.fromEntries(Object.entries(e.response.headers).map(([k, v]) => [k.toLowerCase(), v]));
      encodings.set(e.requestId, { url: e.response.url, encoding: h['content-encoding'] ?? '' });
    });
    cdp.on('Network.loadingFinished', (e) => onWire.set(e.requestId, e.encodedDataLength));
    // Every request of the page and its workers, for the module downloads.
    const wasmRequests = [];
    context.on('request', (r) => { if (r.url().endsWith('.wasm')) wasmRequests.push(r.url()); });

    await page.goto(server.url, { waitUntil: 'commit' });
    // Sample the loading bar while the module downloads.
    const samples = [];
    for (let i = 0; i < 400; i++) {
      const s = await page.evaluate(() => {
        const bar = document.getElementById('cactus_progress');
        return {
          ready: !!window.cactus, error: window.cactusError ?? null,
          value: bar && bar.hasAttribute('value') && !bar.hidden ? bar.value : null,
          text: document.getElementById('cactus_status_text')?.textContent ?? '',
        };
      }).catch(() => null);
      if (s) {
        samples.push(s);
        if (s.ready || s.error) break;
      }
      await page.waitForTimeout(25);
    }
    const last = samples[samples.length - 1];
    assert.ok(last && last.ready, `the editor started: ${JSON.stringify(last)}`);
    const partial = samples.filter((s) => s.value !== null && s.value > 0.05 && s.value < 0.95);
    assert.ok(partial.length >= 2, `the bar moved during the download: ${JSON.stringify(samples.map((s) => s.value))}`);
    assert.ok(partial.some((s) => / of \d+(\.\d)? MB/.test(s.text)), `it says how much: ${partial[0]?.text}`);
    assert.equal(await page.evaluate(() => document.getElementById('cactus_status').hidden), true);

    let total = 0;
    for (const bytes of onWire.values()) total += bytes;
    const wasm = [...encodings.values()].find((r) => r.url.endsWith('.wasm'));
    assert.equal(wasm?.encoding, 'br', 'the module is sent brotli-compressed');
    assert.ok(total < 2e6, `${(total / 1e6).toFixed(2)} MB transferred`);

    // The worker solves with the module the page posted to it: no second download.
    await page.evaluate(() => window.cactus.loadDemo('bar'));
    const scene = await page.evaluate(() => window.cactus.scene());
    await page.evaluate((s) => window.cactus.setScene({
      ...s, handles: [{ ...s.handles[0], translation: [0.3, 0.2, 0] }],
    }), scene);
    await page.waitForFunction(() => {
      const s = window.cactus.solverState();
      return s.converged && !s.preparing && s.totalIterations > 0;
    }, null, { timeout: 120_000 });
    assert.equal(await page.evaluate(() => window.cactus.solverState().engine), 'web worker');
    assert.equal(wasmRequests.length, 1, `module requests: ${wasmRequests.join(', ')}`);
    assert.deepEqual(errors, []);
  } finally {
    await context.close();
    rmSync(userDataDir, { recursive: true, force: true });
  }
});
