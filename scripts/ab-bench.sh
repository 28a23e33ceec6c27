#!/usr/bin/env bash
# A/B speed comparison of the solver at git revision REV (A) against the working tree (B),
# interleaved in one process so that machine load hits both alike (this machine's speed
# drifts by up to 1.5x over minutes, which separate runs cannot see past).
#
#   scripts/ab-bench.sh REV MESH [ITERATIONS] [spokes|rims|smooth] [ROUNDS]
#   scripts/ab-bench.sh HEAD~1 ../shared/meshes/real/armadillo_43k.obj 40 spokes 6
#
# Each round runs the pair twice, A's solver built first and then B's (the one built
# second can get a luckier memory placement). Prints every run's B/A (geometric mean of
# the per-iteration time ratios) and their geometric mean with its standard error
# (< 1: the working tree is faster). One run varies by ±3-5 %; same-version runs
# (REV = working tree) average 1.00-1.02 over 6 rounds at 43k vertices.
# Caveat: the two solvers evict each other's data from the cache, which exaggerates
# gains from saving memory traffic, and can invert the effect of prefetching (a solve
# prefetch that read 0.90 here was 2-4 % slower in separate runs). Confirm every change
# with separate, alternating runs: the `iterate` example's fastest iteration of 100-200
# (min_ms_per_iter) is steadier on this machine than any median.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
rev=${1:?usage: scripts/ab-bench.sh REV MESH [ITERATIONS] [spokes|rims|smooth] [ROUNDS]}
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
cactus-topology = { path = "$ROOT/crates/topology" }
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
rounds=${5:-3}
arg=$energy
for i in $(seq "$rounds"); do
  "$bin" "$mesh" "$iters" "$arg"
  "$bin" "$mesh" "$iters" "$arg" swap
done | tee /dev/stderr | grep -o 'geomean [0-9.]*' | awk '
  { l = log($2); s += l; ss += l * l; n++ }
  END { mu = s / n; sd = sqrt(ss / n - mu * mu);
        printf "B/A %.3f (standard error of the log %.3f, %d runs)\n", exp(mu), sd / sqrt(n), n }'
