#!/usr/bin/env bash
# Installs what Cactus needs. Usage: scripts/setup.sh [build|test]
#   build: the pinned Rust toolchain (rust-toolchain.toml) with rustfmt, clippy and the
#          wasm32-unknown-unknown target.
#   test:  also the wasm32-wasip1 target (the solver under Node), Debian's chromium and
#          mesa-vulkan-drivers (lavapipe), and the npm packages of the browser tests
#          (web/package-lock.json). Nothing downloads a browser.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=scripts/apt.sh
source "$ROOT/scripts/apt.sh"
MODE="${1:-build}"

if ! command -v rustup >/dev/null 2>&1; then
  echo "cactus setup: rustup is missing. Install it (https://rustup.rs), then rerun." >&2
  exit 1
fi
TOOLCHAIN="$(sed -n 's/^channel *= *"\(.*\)"/\1/p' "$ROOT/rust-toolchain.toml")"
# RUSTUP_AUTO_INSTALL=0 in some environments: install the pinned toolchain explicitly.
if ! rustup run "$TOOLCHAIN" rustc --version >/dev/null 2>&1 \
   || ! rustup target list --toolchain "$TOOLCHAIN" --installed 2>/dev/null | grep -q wasm32-unknown-unknown; then
  echo "cactus setup: installing Rust $TOOLCHAIN with wasm32-unknown-unknown"
  rustup toolchain install "$TOOLCHAIN" --profile minimal -c rustfmt -c clippy -t wasm32-unknown-unknown
fi
# The tests also run the solver as wasm32-wasip1 under Node (web/tests/solver-wasm.test.mjs).
if [ "$MODE" = test ] \
   && ! rustup target list --toolchain "$TOOLCHAIN" --installed 2>/dev/null | grep -q wasm32-wasip1; then
  echo "cactus setup: adding the wasm32-wasip1 target"
  rustup target add --toolchain "$TOOLCHAIN" wasm32-wasip1
fi

if [ "$MODE" = test ]; then
  apt_install "cactus setup" chromium mesa-vulkan-drivers || exit 1
  if ! command -v npm >/dev/null 2>&1; then
    echo "cactus setup: Node.js and npm are missing. Run: sudo apt-get install -y nodejs npm" >&2
    exit 1
  fi
  if [ ! -d "$ROOT/web/node_modules/playwright-core" ] || [ ! -d "$ROOT/web/node_modules/pngjs" ]; then
    echo "cactus setup: installing the browser tests' npm packages"
    (cd "$ROOT/web" && npm ci --no-audit --no-fund)
  fi
fi
