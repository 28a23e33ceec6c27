// Benchmark (not a test): the solver's wasm32 build in headless Chromium, the browser
// the editor runs in, with the protocol of `cactus bench` (bottom 10% static, top 10%
// handle rotated 30° and moved): the `iterate` example of crates/arap, built for
// wasm32-wasip1, runs on the page's thread through the WASI shim of web/tests/.
//
//   cargo build --release -p cactus-arap --example iterate --target wasm32-wasip1
//   node web/bench/solver-bench.mjs MESH [ITERATIONS [ROUNDS]]
//
// WASM_PROFILE=web reads the build of the web app's profile instead (`--profile web`: LTO,
// the solver at opt-level 3, the rest at "z"), to compare it with release.
//
// Prints the program's own line (setup, median and fastest ms per iteration, final
// energy) once per round; the first round includes the browser's warm-up. Compare with
// the native `target/release/examples/iterate MESH ITERATIONS`.
import { readFileSync } from 'node:fs';
import { extname, join } from 'node:path';
import { openWasiPage } from '../tests/wasi-chromium.mjs';
import { ROOT } from '../tests/harness.mjs';

const [mesh, iterations = '30', rounds = '1'] = process.argv.slice(2);
if (!mesh) {
  console.error('usage: node web/bench/solver-bench.mjs MESH [ITERATIONS [ROUNDS]]');
  process.exit(2);
}
const targetDir = process.env.CARGO_TARGET_DIR ?? join(ROOT, 'target');
const profile = process.env.WASM_PROFILE ?? 'release';
const program = readFileSync(join(targetDir, 'wasm32-wasip1', profile, 'examples', 'iterate.wasm'));
// The loader picks the format from the extension, so keep it.
const name = `mesh${mesh.endsWith('.gz') ? extname(mesh.slice(0, -3)) + '.gz' : extname(mesh)}`;
const page = await openWasiPage(program, { [name]: readFileSync(mesh) });
try {
  console.log(`${page.version} ${mesh}`);
  for (let r = 0; r < Number(rounds); r++) {
    const out = await page.run(['iterate', `/${name}`, iterations]);
    if (out.exitCode !== 0) {
      console.error(out.stderr);
      process.exitCode = 1;
      break;
    }
    process.stdout.write(out.stdout);
  }
} finally {
  await page.close();
}
