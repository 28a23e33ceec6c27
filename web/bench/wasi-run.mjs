// Runs any wasm32-wasip1 program in headless Chromium and prints its output (bench aid).
//   node web/bench/wasi-run.mjs PROGRAM.wasm [FILE...] -- [ARGS...]
// Each FILE is visible to the program as /<its base name>.
import { readFileSync } from 'node:fs';
import { basename } from 'node:path';
import { openWasiPage } from '../tests/wasi-chromium.mjs';

const argv = process.argv.slice(2);
const dash = argv.indexOf('--');
const [program, ...files] = dash < 0 ? argv : argv.slice(0, dash);
const args = dash < 0 ? [] : argv.slice(dash + 1);
if (!program) {
  console.error('usage: node web/bench/wasi-run.mjs PROGRAM.wasm [FILE...] -- [ARGS...]');
  process.exit(2);
}
const page = await openWasiPage(readFileSync(program),
  Object.fromEntries(files.map((f) => [basename(f), readFileSync(f)])));
try {
  const out = await page.run([basename(program), ...args]);
  process.stdout.write(out.stdout);
  process.stderr.write(out.stderr);
  process.exitCode = out.exitCode;
} finally {
  await page.close();
}
