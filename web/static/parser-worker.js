// The mesh parser's Web Worker: the page posts its compiled WebAssembly.Module first
// (see crates/web/src/parser_worker.rs), then one message per file to parse, which
// `parser_main` (crates/web/src/parser.rs) answers. Messages that arrive while the
// module loads are queued.
import init, { parser_main } from './cactus_web.js';

const queued = [];
const module = await new Promise((resolve) => {
  self.onmessage = (e) => {
    self.onmessage = (later) => queued.push(later.data);
    resolve(e.data);
  };
});
const wasm = await init(module instanceof WebAssembly.Module ? { module_or_path: module } : undefined);
// The size of the worker's wasm memory (bytes), for tests.
self.cactusWasmBytes = () => wasm.memory.buffer.byteLength;
parser_main(queued);
