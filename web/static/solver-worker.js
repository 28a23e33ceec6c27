// The solver's Web Worker. The page posts its compiled WebAssembly.Module first (see
// crates/web/src/worker_engine.rs), so the worker neither downloads nor compiles the
// module again; it then hands every message to `worker_main` (crates/web/src/worker.rs).
// Messages that arrive while the module loads are queued.
import init, { worker_main, heap_live_bytes } from './cactus_web.js';

const queued = [];
const module = await new Promise((resolve) => {
  self.onmessage = (e) => {
    self.onmessage = (later) => queued.push(later.data);
    resolve(e.data);
  };
});
// Anything but a module (an older page): fetch the module next to this script.
const wasm = await init(module instanceof WebAssembly.Module ? { module_or_path: module } : undefined);
// The size of the worker's wasm memory (bytes; it only grows), for the soak test.
self.cactusWasmBytes = () => wasm.memory.buffer.byteLength;
// The bytes allocated and not freed on the worker's heap, for the soak test.
self.cactusHeapBytes = () => heap_live_bytes();
worker_main(queued);
