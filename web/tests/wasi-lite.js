// The few WASI preview1 calls that the solver's benchmark program (the `iterate` example
// of crates/arap, built for wasm32-wasip1) makes, for running it in a browser page:
// arguments, a clock, random bytes, stdout/stderr, and read-only files held in memory
// under one preopened directory "/". Anything else answers ENOSYS.
//
//   const out = runWasi(moduleBytes, ['iterate', '/mesh.ply', '30'], { 'mesh.ply': bytes });
//   // out = { exitCode, stdout, stderr }

const ESUCCESS = 0, EBADF = 8, EINVAL = 28, ENOENT = 44, ENOSYS = 52;
const PREOPEN_FD = 3;

class Exit {
  constructor(code) { this.code = code; }
}

/**
 * Runs a wasm32-wasip1 program to completion (synchronously, on the calling thread).
 * `files` maps a path relative to "/" to its bytes (Uint8Array).
 */
export function runWasi(moduleBytes, args, files) {
  let memory = null;
  const view = () => new DataView(memory.buffer);
  const bytes = () => new Uint8Array(memory.buffer);
  const enc = new TextEncoder();
  const dec = new TextDecoder();
  const out = { 1: '', 2: '' };
  const open = new Map(); // fd -> { data, pos }
  let nextFd = PREOPEN_FD + 1;
  const argBytes = args.map((a) => enc.encode(`${a}\0`));

  const wasi = {
    args_sizes_get(argcPtr, sizePtr) {
      view().setUint32(argcPtr, argBytes.length, true);
      view().setUint32(sizePtr, argBytes.reduce((n, a) => n + a.length, 0), true);
      return ESUCCESS;
    },
    args_get(argvPtr, bufPtr) {
      let p = bufPtr;
      argBytes.forEach((a, i) => {
        view().setUint32(argvPtr + 4 * i, p, true);
        bytes().set(a, p);
        p += a.length;
      });
      return ESUCCESS;
    },
    environ_sizes_get(countPtr, sizePtr) {
      view().setUint32(countPtr, 0, true);
      view().setUint32(sizePtr, 0, true);
      return ESUCCESS;
    },
    environ_get() { return ESUCCESS; },
    clock_time_get(_id, _precision, timePtr) {
      const ns = BigInt(Math.round((performance.timeOrigin + performance.now()) * 1e6));
      view().setBigUint64(timePtr, ns, true);
      return ESUCCESS;
    },
    random_get(ptr, len) {
      for (let off = 0; off < len; off += 65536) {
        crypto.getRandomValues(new Uint8Array(memory.buffer, ptr + off, Math.min(65536, len - off)));
      }
      return ESUCCESS;
    },
    fd_write(fd, iovs, iovsLen, nwrittenPtr) {
      let n = 0;
      for (let k = 0; k < iovsLen; k++) {
        const ptr = view().getUint32(iovs + 8 * k, true);
        const len = view().getUint32(iovs + 8 * k + 4, true);
        if (fd === 1 || fd === 2) out[fd] += dec.decode(bytes().slice(ptr, ptr + len));
        n += len;
      }
      view().setUint32(nwrittenPtr, n, true);
      return fd === 1 || fd === 2 ? ESUCCESS : EBADF;
    },
    fd_read(fd, iovs, iovsLen, nreadPtr) {
      const f = open.get(fd);
      if (!f) return EBADF;
      let n = 0;
      for (let k = 0; k < iovsLen; k++) {
        const ptr = view().getUint32(iovs + 8 * k, true);
        const len = view().getUint32(iovs + 8 * k + 4, true);
        const chunk = f.data.subarray(f.pos, Math.min(f.data.length, f.pos + len));
        bytes().set(chunk, ptr);
        f.pos += chunk.length;
        n += chunk.length;
        if (chunk.length < len) break;
      }
      view().setUint32(nreadPtr, n, true);
      return ESUCCESS;
    },
    fd_close(fd) { return open.delete(fd) ? ESUCCESS : EBADF; },
    fd_fdstat_get(fd, ptr) {
      const type = fd <= 2 ? 2 : fd === PREOPEN_FD ? 3 : open.has(fd) ? 4 : -1;
      if (type < 0) return EBADF;
      bytes().fill(0, ptr, ptr + 24);
      view().setUint8(ptr, type);
      view().setBigUint64(ptr + 8, 0xffffffffffffffffn, true);
      view().setBigUint64(ptr + 16, 0xffffffffffffffffn, true);
      return ESUCCESS;
    },
    fd_filestat_get(fd, ptr) {
      const f = open.get(fd);
      if (!f) return EBADF;
      bytes().fill(0, ptr, ptr + 64);
      view().setUint8(ptr + 16, 4); // regular file
      view().setBigUint64(ptr + 24, 1n, true);
      view().setBigUint64(ptr + 32, BigInt(f.data.length), true);
      return ESUCCESS;
    },
    fd_prestat_get(fd, ptr) {
      if (fd !== PREOPEN_FD) return EBADF;
      view().setUint8(ptr, 0); // a directory
      view().setUint32(ptr + 4, 1, true); // its name, "/", is one byte
      return ESUCCESS;
    },
    fd_prestat_dir_name(fd, ptr, len) {
      if (fd !== PREOPEN_FD || len < 1) return EBADF;
      bytes().set(enc.encode('/'), ptr);
      return ESUCCESS;
    },
    path_open(dirFd, _dirFlags, pathPtr, pathLen, oflags, _rb, _ri, _fdflags, fdPtr) {
      if (dirFd !== PREOPEN_FD) return EBADF;
      if (oflags !== 0) return EINVAL; // create, truncate, directory: read-only files only
      const path = dec.decode(bytes().slice(pathPtr, pathPtr + pathLen)).replace(/^\/+/, '');
      const data = files[path];
      if (!data) return ENOENT;
      const fd = nextFd++;
      open.set(fd, { data, pos: 0 });
      view().setUint32(fdPtr, fd, true);
      return ESUCCESS;
    },
    proc_exit(code) { throw new Exit(code); },
  };
  const imports = {
    wasi_snapshot_preview1: new Proxy(wasi, {
      get: (target, name) => target[name] ?? (() => ENOSYS),
    }),
  };
  const module = new WebAssembly.Module(moduleBytes);
  const instance = new WebAssembly.Instance(module, imports);
  memory = instance.exports.memory;
  let exitCode = 0;
  try {
    instance.exports._start();
  } catch (e) {
    if (!(e instanceof Exit)) throw e;
    exitCode = e.code;
  }
  return { exitCode, stdout: out[1], stderr: out[2] };
}
