#!/usr/bin/env bash
# Our ARAP solver against CGAL's Surface_mesh_deformation (a benchmark, not a test: never
# run by scripts/test.sh or .ci/run). Installs libcgal-dev and libeigen3-dev when missing
# (as root; otherwise prints the sudo line), compiles tools/cgal-sre/sre_arap.cpp into
# target/cgal-sre/, builds the cgal_compare example in release and runs it over the
# corpus meshes that exist ($CACTUS_MESHES, default ../shared/meshes), both edits each.
#
# Usage: scripts/cgal-compare.sh [sre|arap|rims] [cgal_compare options...]
#   sre (default): CGAL's SRE_ARAP vs our smooth-rotations energy
#   arap:          CGAL's ORIGINAL_ARAP vs our spokes energy (no bending term)
#   rims:          CGAL's SPOKES_AND_RIMS vs our spokes-and-rims energy
# Further options go to the example (e.g. --solver JSON, --iterations N, --json,
# --start rest); by default ours runs from both starts (rest, and CGAL's Laplacian
# solve). See tools/cgal-sre/README.md.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=scripts/apt.sh
source "$ROOT/scripts/apt.sh"
cd "$ROOT"
ALGORITHM="${1:-sre}"
[ $# -gt 0 ] && shift

apt_install "cgal-compare" libcgal-dev libeigen3-dev g++ || exit 1

TARGET="${CARGO_TARGET_DIR:-$ROOT/target}"
BIN="$TARGET/cgal-sre/sre_arap"
SRC="$ROOT/tools/cgal-sre/sre_arap.cpp"
mkdir -p "$TARGET/cgal-sre"
if [ ! -x "$BIN" ] || [ "$SRC" -nt "$BIN" ]; then
  echo "cgal-compare: compiling $SRC"
  g++ -std=c++17 -O3 -march=native -DNDEBUG -DCGAL_EIGEN3_ENABLED -I/usr/include/eigen3 \
    "$SRC" -o "$BIN"
fi
cargo build --release -p cactus-arap --example cgal_compare

MESHES="${CACTUS_MESHES:-../shared/meshes}"
case "$MESHES" in /*) ;; *) MESHES="$ROOT/$MESHES" ;; esac
list=()
for m in real/dino_14k.off real/armadillo_43k.obj real/nefertiti_50k.obj real/igea_134k.ply \
         ladder/arm_200k.ply; do
  if [ -f "$MESHES/$m" ]; then
    list+=("$MESHES/$m")
  else
    echo "cgal-compare: $MESHES/$m not found, skipped" >&2
  fi
done
if [ ${#list[@]} -eq 0 ]; then
  echo "cgal-compare: no mesh of the list in $MESHES (set CACTUS_MESHES)" >&2
  exit 1
fi
"$TARGET/release/examples/cgal_compare" --cgal "$BIN" --algorithm "$ALGORITHM" \
  --start rest,laplacian "${list[@]}" "$@"
