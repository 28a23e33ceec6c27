#!/usr/bin/env bash
# A/B speed comparison of the solver at git revision REV (A) against the working tree (B),
# interleaved in one process so that machine load hits both alike (this machine's speed
# drifts by up to 1.5x over minutes, which separate runs cannot see past).
#
#   scripts/ab-bench.sh REV MESH [ITERATIONS] [rims]
#   scripts/ab-bench.sh HEAD~1 ../shared/meshes/real/armadillo_43k.obj 60
#
# Prints B/A per build order and combined (< 1: the working tree is faster). Same-version
# runs (REV = working tree) give 1.00 ± 0.01 at 43k vertices.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
rev=${1:?usage: scripts/ab-bench.sh REV MESH [ITERATIONS] [rims]}
mesh=$(realpath "${2:?mesh file}")
iters=${3:-40}
energy=${4:-spokes}
work="$ROOT/target/ab-bench"
rm -rf "$work/a" "$work/b"
mkdir -p "$work/a" "$work/b" "$work/src"
git -C "$ROOT" archive "$rev" crates/arap/src | tar -x -C "$work/a" --strip-components=2
cp -r "$ROOT/crates/arap/src" "$work/b/"
for v in a b; do
  cat > "$work/$v/Cargo.toml" <<EOT
[package]
name = "cactus-arap-$v"
version = "0.0.0"
edition = "2024"
[dependencies]
$(sed -n '/^faer = /p; /^serde = /p; /^serde_json = /p' "$ROOT/Cargo.toml")
EOT
done
cp "$ROOT/scripts/ab-bench/main.rs" "$work/src/main.rs"
cp "$ROOT/rust-toolchain.toml" "$work/"
cat > "$work/Cargo.toml" <<EOT
[package]
name = "abbench"
version = "0.0.0"
edition = "2024"
[dependencies]
a = { path = "a", package = "cactus-arap-a" }
b = { path = "b", package = "cactus-arap-b" }
cactus-mesh = { path = "$ROOT/crates/mesh" }
[workspace]
EOT
(cd "$work" && CARGO_TARGET_DIR="$work/target" cargo build --release --quiet)
bin="$work/target/release/abbench"
arg=$([ "$energy" = rims ] && echo rims || echo spokes)
x=$("$bin" "$mesh" "$iters" "$arg")
y=$("$bin" "$mesh" "$iters" "$arg" swap)
echo "A-first: $x"
echo "B-first: $y"
gx=$(grep -o 'geomean [0-9.]*' <<<"$x" | awk '{print $2}')
gy=$(grep -o 'geomean [0-9.]*' <<<"$y" | awk '{print $2}')
awk -v a="$gx" -v b="$gy" 'BEGIN { printf "B/A combined %.3f\n", sqrt(a * b) }'
