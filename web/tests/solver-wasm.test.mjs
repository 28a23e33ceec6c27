// The solver compiled to wasm32 gives the native build's results, bit for bit, with a
// simplicial factor (faer's) and with a supernodal one (the crate's multifrontal code). Runs crates/arap/examples/iterate natively (built by
// `cargo test --workspace`) and as wasm32-wasip1 (scripts/test.sh builds it) under Node's
// WASI and in headless Chromium, on real meshes from ../shared/meshes.
import { test } from "node:test";
import assert from "node:assert/strict";
import { spawnSync } from "node:child_process";
import { closeSync, existsSync, mkdtempSync, openSync, readFileSync, rmSync } from "node:fs";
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
const meshes = path.resolve(root, "../shared/meshes");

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

function both(mesh, iterations, extra = []) {
  for (const f of [nativeBin, wasmBin]) {
    assert.ok(existsSync(f), `${f} is missing: run cargo test --workspace, then ` +
      "cargo build --release -p cactus-arap --example iterate --target wasm32-wasip1");
  }
  const file = path.join(meshes, mesh);
  assert.ok(existsSync(file), `${file} is missing (the shared meshes sit beside the project)`);
  const args = [file, String(iterations), "--bits", ...extra];
  const native = run(nativeBin, args);
  const wasm = run(process.execPath, ["--no-warnings", runner, wasmBin, ...args]);
  assert.equal(native.energies.length, iterations + 1);
  assert.equal(wasm.energies.length, iterations + 1);
  return { native, wasm };
}

test("simplicial factor: wasm32 gives the native bits", () => {
  // 11k vertices, one boundary loop: faer picks a simplicial factor.
  const { native, wasm } = both("real/camelhead_11381_boundary.off", 8);
  assert.deepEqual(wasm.energies, native.energies);
  assert.equal(wasm.shape.length, native.shape.length);
  assert.ok(wasm.shape.every((x, k) => x === native.shape[k]), "shapes differ");
});

test("simplicial factor, spokes-and-rims: wasm32 gives the native bits", () => {
  // The folded spokes-and-rims cells: AVX-512 gathers natively, the scalar loop on wasm32.
  const { native, wasm } = both("real/camelhead_11381_boundary.off", 8, ["--energy", "spokes-and-rims"]);
  assert.deepEqual(wasm.energies, native.energies);
  const spokes = both("real/camelhead_11381_boundary.off", 1);
  assert.notEqual(native.energies[0], spokes.native.energies[0], "the energy option was ignored");
  assert.equal(wasm.shape.length, native.shape.length);
  assert.ok(wasm.shape.every((x, k) => x === native.shape[k]), "shapes differ");
});

test("in Chromium too, wasm32 gives the native bits", async () => {
  // camelhead: a simplicial factor (faer's); armadillo_43k: a supernodal one (the crate's).
  const cases = [
    ["real/camelhead_11381_boundary.off", "mesh.off", 8],
    ["real/armadillo_43k.obj", "mesh.obj", 4],
  ];
  assert.ok(existsSync(nativeBin) && existsSync(wasmBin), "build the native and wasm32 examples first");
  const files = Object.fromEntries(cases.map(([mesh, name]) => [name, readFileSync(path.join(meshes, mesh))]));
  const page = await openWasiPage(readFileSync(wasmBin), files);
  try {
    for (const [mesh, name, iterations] of cases) {
      const native = run(nativeBin, [path.join(meshes, mesh), String(iterations), "--bits"]);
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
});

test("supernodal factor: wasm32 gives the native bits", () => {
  // 43k vertices: a supernodal factor, whose large fronts go through the crate's tiled
  // dense kernels (AVX-512 natively, SIMD128 on wasm32) in one fixed order of operations.
  const { native, wasm } = both("real/armadillo_43k.obj", 6);
  assert.deepEqual(wasm.energies, native.energies);
  assert.equal(wasm.shape.length, native.shape.length);
  assert.ok(wasm.shape.every((x, k) => x === native.shape[k]), "shapes differ");
  // The run moved the mesh: the comparison is not of two starting shapes.
  assert.notEqual(native.energies[6], native.energies[0]);
});
