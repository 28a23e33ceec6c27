// The solver's Web Worker. It loads the same wasm module as the page and hands every
// message to `worker_main` (crates/web/src/worker.rs); messages that arrive while the
// module loads are queued.
import init, { worker_main } from './cactus_web.js';

const queued = [];
self.onmessage = (e) => queued.push(e.data);
await init();
worker_main(queued);
