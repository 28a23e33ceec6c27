// Shared helpers of the browser tests: the server, Chromium per backend, screenshots.
import { spawn } from 'node:child_process';
import { mkdirSync, rmSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { PNG } from 'pngjs';

export const ROOT = join(dirname(fileURLToPath(import.meta.url)), '..', '..');
export const ARTIFACTS = join(ROOT, 'web', 'artifacts');
mkdirSync(ARTIFACTS, { recursive: true });

/** Debian's Chromium (or $CHROMIUM). */
export const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
/** Flags every headless run gets (shared/notes/toolchain.md). */
export const BASE_FLAGS = [
  '--no-sandbox', '--no-first-run', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--disable-quic',
];
/** Flag sets from shared/notes/toolchain.md: no single set gives both backends. */
export const BACKEND_FLAGS = {
  webgpu: ['--enable-unsafe-webgpu', '--enable-features=Vulkan', '--use-angle=vulkan',
           '--use-vulkan=swiftshader', '--enable-unsafe-swiftshader'],
  webgl2: ['--enable-unsafe-swiftshader'],
};

/** Serves dist/ with the project's own server (`cargo xtask serve --no-build`). */
export async function startServer(port) {
  const proc = spawn('cargo', ['xtask', 'serve', '--no-build', '--port', String(port)], {
    cwd: ROOT, stdio: ['ignore', 'pipe', 'pipe'],
  });
  let output = '';
  await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`server did not start: ${output}`)), 120_000);
    const onData = (d) => {
      output += d;
      if (output.includes(`http://127.0.0.1:${port}/`)) { clearTimeout(timer); resolve(); }
    };
    proc.stdout.on('data', onData);
    proc.stderr.on('data', onData);
    proc.on('exit', (code) => { clearTimeout(timer); reject(new Error(`server exited ${code}: ${output}`)); });
  });
  return { url: `http://127.0.0.1:${port}/`, stop: () => proc.kill('SIGTERM') };
}

/** Launches headless Chromium with the flag set of `backend` and opens the editor. */
export async function openEditor(url, backend, { width = 1280, height = 800 } = {}) {
  const userDataDir = join(ARTIFACTS, `profile-${backend}-${process.pid}`);
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: CHROMIUM,
    headless: true,
    args: [...BASE_FLAGS, ...BACKEND_FLAGS[backend], `--window-size=${width},${height}`],
    viewport: { width, height },
    timeout: 60_000,
  });
  const page = context.pages()[0] ?? await context.newPage();
  const consoleErrors = [];
  page.on('console', (msg) => { if (msg.type() === 'error') consoleErrors.push(msg.text()); });
  page.on('pageerror', (err) => consoleErrors.push(String(err)));
  await page.goto(url);
  await page.waitForFunction(() => window.cactus || window.cactusError, null, { timeout: 90_000 });
  const startError = await page.evaluate(() => window.cactusError ?? null);
  if (startError) throw new Error(`editor did not start under ${backend}: ${startError}`);
  const close = async () => {
    await context.close();
    rmSync(userDataDir, { recursive: true, force: true });
  };
  return { context, page, consoleErrors, close };
}

/** Takes a screenshot, saves it under web/artifacts/NAME.png, and decodes it. */
export async function screenshot(page, name) {
  const buf = await page.screenshot({ path: join(ARTIFACTS, `${name}.png`) });
  return PNG.sync.read(buf);
}

/** RGB of pixel (x, y) of a decoded PNG. */
export function pixel(png, x, y) {
  const i = (png.width * Math.round(y) + Math.round(x)) * 4;
  return [png.data[i], png.data[i + 1], png.data[i + 2]];
}

/** Colour distance (sum of absolute channel differences). */
export function colorDistance(a, b) {
  return Math.abs(a[0] - b[0]) + Math.abs(a[1] - b[1]) + Math.abs(a[2] - b[2]);
}

/** Fraction of pixels inside rect [x, y, w, h] that differ by more than `tol` between images. */
export function changedFraction(a, b, [x0, y0, w, h], tol = 24) {
  let changed = 0, total = 0;
  for (let y = Math.floor(y0); y < y0 + h; y += 2) {
    for (let x = Math.floor(x0); x < x0 + w; x += 2) {
      total += 1;
      if (colorDistance(pixel(a, x, y), pixel(b, x, y)) > tol) changed += 1;
    }
  }
  return changed / Math.max(total, 1);
}

/** Drags the mouse from `from` to `to` in small steps with `button`. */
export async function drag(page, from, to, { button = 'left', steps = 20 } = {}) {
  await page.mouse.move(from[0], from[1]);
  await page.waitForTimeout(50);
  await page.mouse.down({ button });
  for (let i = 1; i <= steps; i++) {
    const t = i / steps;
    await page.mouse.move(from[0] + (to[0] - from[0]) * t, from[1] + (to[1] - from[1]) * t);
    await page.waitForTimeout(16);
  }
  await page.mouse.up({ button });
  await page.waitForTimeout(50);
}

/** Waits until the editor has rendered `n` more GPU frames (the picture is current). */
export async function waitFrames(page, n = 3) {
  const start = await page.evaluate(() => window.cactus.stats().gpuFrames);
  await page.waitForFunction((s) => window.cactus.stats().gpuFrames >= s, start + n, { timeout: 30_000 });
  await page.waitForTimeout(100);
}
