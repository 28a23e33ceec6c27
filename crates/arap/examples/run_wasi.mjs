// Runs a wasm32-wasip1 program under Node 20 with the host file system visible at "/".
// usage: node --no-warnings crates/arap/examples/run_wasi.mjs PROGRAM.wasm ARGS...
import { readFile } from "node:fs/promises";
import { WASI } from "node:wasi";
import { argv, exit } from "node:process";

const [wasmPath, ...args] = argv.slice(2);
// returnOnExit: false, so that the program's exit ends Node at once: unwinding out of
// `start()` (the default) crashes Node 20 inside V8 after a large factorization.
const wasi = new WASI({
  version: "preview1",
  args: [wasmPath, ...args],
  preopens: { "/": "/" },
  returnOnExit: false,
});
const module = await WebAssembly.compile(await readFile(wasmPath));
const instance = await WebAssembly.instantiate(module, wasi.getImportObject());
exit(wasi.start(instance) ?? 0);
