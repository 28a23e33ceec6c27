#!/usr/bin/env bash
# Builds the web app (wasm + bindings into dist/) and serves it on http://127.0.0.1:8080.
# Extra arguments go to `cargo xtask serve` (e.g. --port 9000).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh" build
cd "$ROOT"
exec cargo xtask serve "$@"
