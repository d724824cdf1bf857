#!/usr/bin/env bash
# Runs texgraph's threaded paths through a ThreadSanitizer build's binary (-DTEXGRAPH_TSAN=ON,
# see docs/building.md#threadsanitizer): 2D bakes with several threads and small tiles, with
# mip pyramids; a 3D bake to VDB (slabs, leaves filled in parallel) and to a DDS volume with
# mips (3D downsampling); mip of a file; previews with shadows, a live solid graph, a normal
# map and displacement. Any ThreadSanitizer report fails the run (exit 66), and so does any
# command that fails.
# Usage: python-free-tests/tsan_cli.sh BUILD_DIR [THREADS]
set -euo pipefail
build=${1:?usage: tsan_cli.sh BUILD_DIR [THREADS]}
threads=${2:-4}
root=$(cd "$(dirname "$0")/.." && pwd)
tg=$build/texgraph
out=$(mktemp -d /tmp/texgraph-tsan.XXXXXX)
trap 'rm -rf "$out"' EXIT
export TSAN_OPTIONS="halt_on_error=1 exitcode=66 second_deadlock_stack=1 suppressions=$root/python-free-tests/tsan.supp ${TSAN_OPTIONS:-}"
run() {
  echo "tsan: texgraph $*"
  "$tg" "$@" -q
}
for s in marble wood scattered_stones tiles stone_material; do
  run bake "$root/samples/$s.json" --size 96 --threads "$threads" --tile-size 16 -o "$out/$s.exr"
done
run bake "$root/samples/marble.json" --size 128 --threads "$threads" --tile-size 32 --mips -o "$out/marble_mips.exr"
run bake "$root/samples/cloud_volume.json" --size 24x24x24 --threads "$threads" --slab-depth 8 -o "$out/cloud.vdb"
run bake "$root/samples/cloud_volume.json" --size 16x16x16 --threads "$threads" --mips -o "$out/cloud.dds"
run mip "$out/marble.exr" --threads "$threads" --filter lanczos3 -o "$out/marble_lanczos.exr"
run preview --mesh torus --graph "$root/samples/tiles.json" --texture-size 64 --shadows --shadow-res 256 \
  --threads "$threads" --size 96x64 -o "$out/torus.png"
run preview --mesh sphere --graph "$root/samples/marble.json" --solid --threads "$threads" --size 64x64 -o "$out/solid.exr"
run preview --mesh cube --texture "$out/wood.exr" --normal-map "$out/tiles.exr" --height-map "$out/marble.exr" \
  --displace 0.05 --shadows --shadow-res 128 --anisotropy 4 --threads "$threads" --size 64x64 -o "$out/cube.png"
echo "tsan: no report"
