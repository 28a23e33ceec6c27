// The solver compiled to wasm32 gives the native build's results, bit for bit, with a
// simplicial factor (faer's) and with a supernodal one (the crate's multifrontal code). Runs crates/arap/examples/iterate natively (built by
// `cargo test --workspace`) and as wasm32-wasip1 (scripts/test.sh builds it) under Node's
// WASI and in headless Chromium: on real meshes from the corpus, CACTUS_MESHES (relative to
// the repository root; by default ../shared/meshes), in the "corpus" tests, which are
// skipped with a line saying why when it is missing; and always on meshes generated here.
import { after, test } from "node:test";
import assert from "node:assert/strict";
import { spawnSync } from "node:child_process";
import { closeSync, existsSync, mkdtempSync, openSync, readFileSync, rmSync, statSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { openWasiPage } from "./wasi-chromium.mjs";

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "../..");
const targetDir = process.env.CARGO_TARGET_DIR
  ? path.resolve(root, process.env.CARGO_TARGET_DIR)
  : path.join(root, "target");
const nativeBin = path.join(targetDir, "debug/examples/iterate");
const wasmBin = path.join(targetDir, "wasm32-wasip1/release/examples/iterate.wasm");
const runner = path.join(root, "crates/arap/examples/run_wasi.mjs");
const meshes = path.resolve(root, process.env.CACTUS_MESHES || "../shared/meshes");
const haveCorpus = existsSync(meshes) && statSync(meshes).isDirectory();
const noCorpus = `${meshes} not found (the real-mesh corpus; set CACTUS_MESHES to its directory to run it)`;

/**
 * A test of the corpus suite. Without the corpus it is skipped, and one line says so;
 * with it, one line says it runs (scripts/test.sh counts both).
 */
function corpusTest(name, fn) {
  if (!haveCorpus) {
    process.stderr.write(`corpus: skipped ${name}: ${noCorpus}\n`);
    return test(name, { skip: noCorpus }, fn);
  }
  return test(name, (t) => {
    process.stderr.write(`corpus: running ${name} on ${meshes}\n`);
    return fn(t);
  });
}

const generatedDir = mkdtempSync(path.join(tmpdir(), "cactus-generated-"));
after(() => rmSync(generatedDir, { recursive: true, force: true }));

/**
 * Writes an OFF file of a wavy, jittered `nx` × `ny` sheet (one boundary loop, irregular
 * triangles, twice as long in x as in y) into a scratch directory; returns its path.
 */
function generatedSheet(nx, ny) {
  let seed = 12345;
  const rand = () => {
    seed = (Math.imul(seed, 1103515245) + 12345) >>> 0;
    return seed / 2 ** 32 - 0.5;
  };
  const h = 1 / (ny - 1);
  const lines = ["OFF", `${nx * ny} ${2 * (nx - 1) * (ny - 1)} 0`];
  for (let j = 0; j < ny; j++) {
    for (let i = 0; i < nx; i++) {
      const x = (2 * i) / (nx - 1) + 0.3 * h * rand();
      const y = j / (ny - 1) + 0.3 * h * rand();
      lines.push(`${x} ${y} ${0.1 * Math.sin(6 * x) * Math.cos(5 * y) + 0.1 * h * rand()}`);
    }
  }
  for (let j = 0; j + 1 < ny; j++) {
    for (let i = 0; i + 1 < nx; i++) {
      const v = j * nx + i;
      // Alternating diagonals: vertices of valence 4 and 8.
      if ((i + j) % 2 === 0) lines.push(`3 ${v} ${v + 1} ${v + nx + 1}`, `3 ${v} ${v + nx + 1} ${v + nx}`);
      else lines.push(`3 ${v} ${v + 1} ${v + nx}`, `3 ${v + 1} ${v + nx + 1} ${v + nx}`);
    }
  }
  const file = path.join(generatedDir, `sheet_${nx}x${ny}.off`);
  writeFileSync(file, lines.join("\n") + "\n");
  return file;
}

// 4,000 vertices: below the size from which the crate forces a supernodal factor (16,384
// free vertices), where faer picks a simplicial one.
const smallSheet = generatedSheet(80, 50);
// 26,000 vertices (about 21,000 free): a supernodal factor.
const largeSheet = generatedSheet(230, 115);

function run(cmd, args) {
  // stdout into a file: Node's WASI cannot write megabytes into a non-blocking pipe.
  const out = path.join(mkdtempSync(path.join(tmpdir(), "cactus-iterate-")), "stdout");
  const fd = openSync(out, "w");
  const r = spawnSync(cmd, args, { encoding: "utf8", stdio: ["ignore", fd, "pipe"] });
  closeSync(fd);
  assert.equal(r.status, 0, `${cmd} ${args.join(" ")} failed: ${r.stderr}`);
  const stdout = readFileSync(out, "utf8");
  rmSync(path.dirname(out), { recursive: true, force: true });
  return parse(stdout, cmd);
}

/** The `energies` and `shape` lines of the program's `--bits` output. */
function parse(stdout, cmd) {
  const line = (key) => {
    const l = stdout.split("\n").find((x) => x.startsWith(key + " "));
    assert.ok(l, `no "${key}" line from ${cmd}`);
    return l.slice(key.length + 1).split(",");
  };
  return { energies: line("energies"), shape: line("shape") };
}

/** Runs `file` (a mesh path) natively and as wasm32 under Node. */
function both(file, iterations, extra = []) {
  for (const f of [nativeBin, wasmBin]) {
    assert.ok(existsSync(f), `${f} is missing: run cargo test --workspace, then ` +
      "cargo build --release -p cactus-arap --example iterate --target wasm32-wasip1");
  }
  assert.ok(existsSync(file), `${file} is missing`);
  const args = [file, String(iterations), "--bits", ...extra];
  const native = run(nativeBin, args);
  const wasm = run(process.execPath, ["--no-warnings", runner, wasmBin, ...args]);
  assert.equal(native.energies.length, iterations + 1);
  assert.equal(wasm.energies.length, iterations + 1);
  return { native, wasm };
}

/** `file` (a mesh path) natively and as wasm32 under Node: the same energies and shape. */
function assertSameBits(file, iterations) {
  const { native, wasm } = both(file, iterations);
  assert.deepEqual(wasm.energies, native.energies);
  assert.equal(wasm.shape.length, native.shape.length);
  assert.ok(wasm.shape.every((x, k) => x === native.shape[k]), "shapes differ");
  return native;
}

/** The same with spokes-and-rims, which must not be the spokes energy. */
function assertSameBitsWithRims(file, iterations) {
  // The folded spokes-and-rims cells: AVX-512 gathers natively, the scalar loop on wasm32.
  const { native, wasm } = both(file, iterations, ["--energy", "spokes-and-rims"]);
  assert.deepEqual(wasm.energies, native.energies);
  const spokes = both(file, 1);
  assert.notEqual(native.energies[0], spokes.native.energies[0], "the energy option was ignored");
  assert.equal(wasm.shape.length, native.shape.length);
  assert.ok(wasm.shape.every((x, k) => x === native.shape[k]), "shapes differ");
}

/**
 * The accelerated methods (Anderson mixing, the multilevel start with its coarse levels):
 * the same bits natively and as wasm32, and not the plain iteration's energies.
 */
function assertSameBitsAccelerated(file, iterations) {
  for (const method of ["anderson", "multilevel"]) {
    const { native, wasm } = both(file, iterations, ["--method", method]);
    assert.deepEqual(wasm.energies, native.energies, `${method}: energies differ`);
    assert.equal(wasm.shape.length, native.shape.length);
    assert.ok(wasm.shape.every((x, k) => x === native.shape[k]), `${method}: shapes differ`);
    const plain = both(file, iterations);
    assert.notEqual(native.energies[iterations], plain.native.energies[iterations],
      `${method}: the method option was ignored`);
    assert.ok(native.energies[iterations] < plain.native.energies[iterations],
      `${method} ends above the plain iteration after ${iterations} iterations`);
  }
}

/**
 * The smooth-rotations energy (coloured Gauss–Seidel rotations, and Anderson mixing of the
 * shape with the rotations): the same bits natively and as wasm32, and neither the spokes
 * energy's nor, at α = 0, anything but it.
 */
function assertSameBitsSmooth(file, iterations) {
  for (const method of ["local-global", "anderson"]) {
    const args = ["--energy", "smooth-rotations", "--smoothness", "0.02", "--method", method];
    const { native, wasm } = both(file, iterations, args);
    assert.deepEqual(wasm.energies, native.energies, `${method}: energies differ`);
    assert.equal(wasm.shape.length, native.shape.length);
    assert.ok(wasm.shape.every((x, k) => x === native.shape[k]), `${method}: shapes differ`);
    const spokes = both(file, iterations, ["--method", method]);
    assert.notEqual(native.energies[iterations], spokes.native.energies[iterations],
      `${method}: the energy option was ignored`);
    const zero = both(file, iterations, ["--energy", "smooth-rotations", "--smoothness", "0", "--method", method]);
    assert.deepEqual(zero.native.energies, spokes.native.energies, `${method}: α = 0 is not spokes`);
  }
}

/** `cases` ([mesh path, name in the page, iterations]) in Chromium against the native build. */
async function assertSameBitsInChromium(cases) {
  assert.ok(existsSync(nativeBin) && existsSync(wasmBin), "build the native and wasm32 examples first");
  const files = Object.fromEntries(cases.map(([file, name]) => [name, readFileSync(file)]));
  const page = await openWasiPage(readFileSync(wasmBin), files);
  try {
    for (const [mesh, name, iterations] of cases) {
      const native = run(nativeBin, [mesh, String(iterations), "--bits"]);
      const out = await page.run(["iterate", `/${name}`, String(iterations), "--bits"]);
      assert.equal(out.exitCode, 0, out.stderr);
      const browser = parse(out.stdout, page.version);
      assert.equal(browser.energies.length, iterations + 1, mesh);
      assert.deepEqual(browser.energies, native.energies, mesh);
      assert.equal(browser.shape.length, native.shape.length, mesh);
      assert.ok(browser.shape.every((x, k) => x === native.shape[k]), `${mesh}: shapes differ`);
    }
  } finally {
    await page.close();
  }
}

const camelhead = () => path.join(meshes, "real/camelhead_11381_boundary.off");
const armadillo = () => path.join(meshes, "real/armadillo_43k.obj");

corpusTest("camelhead_11381, simplicial factor: wasm32 gives the native bits", () => {
  // 11k vertices, one boundary loop: faer picks a simplicial factor.
  assertSameBits(camelhead(), 8);
});

corpusTest("camelhead_11381, simplicial factor, spokes-and-rims: wasm32 gives the native bits", () => {
  assertSameBitsWithRims(camelhead(), 8);
});

corpusTest("camelhead_11381 and armadillo_43k in Chromium too: wasm32 gives the native bits", async () => {
  // camelhead: a simplicial factor (faer's); armadillo_43k: a supernodal one (the crate's).
  await assertSameBitsInChromium([
    [camelhead(), "mesh.off", 8],
    [armadillo(), "mesh.obj", 4],
  ]);
});

corpusTest("armadillo_43k, supernodal factor: wasm32 gives the native bits", () => {
  // 43k vertices: a supernodal factor, whose large fronts go through the crate's tiled
  // dense kernels (AVX-512 natively, SIMD128 on wasm32) in one fixed order of operations.
  const native = assertSameBits(armadillo(), 6);
  // The run moved the mesh: the comparison is not of two starting shapes.
  assert.notEqual(native.energies[6], native.energies[0]);
});

test("generated sheet, simplicial factor: wasm32 gives the native bits", () => {
  const native = assertSameBits(smallSheet, 8);
  assert.notEqual(native.energies[8], native.energies[0]);
});

test("generated sheet, simplicial factor, spokes-and-rims: wasm32 gives the native bits", () => {
  assertSameBitsWithRims(smallSheet, 8);
});

test("generated sheet, supernodal factor: wasm32 gives the native bits", () => {
  // Large fronts: the crate's tiled dense kernels, as for armadillo_43k.
  const native = assertSameBits(largeSheet, 6);
  assert.notEqual(native.energies[6], native.energies[0]);
});

test("generated sheet, accelerated methods (multilevel with coarse levels): wasm32 gives the native bits", () => {
  assertSameBitsAccelerated(largeSheet, 25);
});

corpusTest("armadillo_43k, accelerated methods: wasm32 gives the native bits", () => {
  assertSameBitsAccelerated(armadillo(), 25);
});

test("generated sheet, smooth-rotations energy: wasm32 gives the native bits", () => {
  assertSameBitsSmooth(smallSheet, 12);
});

corpusTest("armadillo_43k, smooth-rotations energy: wasm32 gives the native bits", () => {
  assertSameBitsSmooth(armadillo(), 8);
});

test("generated sheets in Chromium too: wasm32 gives the native bits", async () => {
  await assertSameBitsInChromium([
    [smallSheet, "small.off", 8],
    [largeSheet, "large.off", 4],
  ]);
});
