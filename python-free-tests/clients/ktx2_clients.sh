#!/usr/bin/env bash
# KTX2 files read by a real client: the ktx-parse package (npm), through check_ktx2.mjs,
# for every format family (uncompressed 8-bit, sRGB, half float, 16-bit single channel,
# BC1/BC3/BC4/BC5/BC7), each a full mip chain of an odd-sized bake whose level bytes must
# equal the DDS writer's for the same texture.
# ktx2_clients.sh BUILD_DIR SOURCE_DIR
# Exit 77 (CTest: skipped) only when node or BUILD_DIR/npm/node_modules/ktx-parse (.ci/run
# installs it) is not installed.
set -uo pipefail
build=$1 src=$2
texgraph=$build/texgraph
modules=$build/npm/node_modules
if ! command -v node >/dev/null || [ ! -d "$modules/ktx-parse" ]; then
  echo "SKIPPED: node or $modules/ktx-parse is not installed (npm install --prefix $build/npm ktx-parse)"
  exit 77
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

graph=$src/samples/stone_material.json
# output format -> one KTX2 and one DDS of the same output and format, 100x60 with its chain.
bake() {
  local output=$1 format=$2
  for ext in ktx2 dds; do
    "$texgraph" bake "$graph" --size 100x60 --mips --output "$output" --dds-format "$format" -q \
      -o "$work/${output}_$format.$ext" || fail "bake $output as $format .$ext"
  done
}
bake albedo rgba8_srgb
bake albedo rgba8
bake albedo rgba16f
bake albedo bc1_srgb
bake albedo bc3
bake albedo bc7_srgb
bake normal bc5
bake normal bc7
bake height bc4
bake height r16

case_json() {  # name vkFormat blockBytes texelBytes colorModel transferFunction samples
  printf '{"ktx2": "%s", "dds": "%s", "vkFormat": %s, "width": 100, "height": 60, "blockBytes": %s, "texelBytes": %s, "colorModel": %s, "transferFunction": %s, "samples": %s}' \
    "$work/$1.ktx2" "$work/$1.dds" "$2" "$3" "$4" "$5" "$6" "$7"
}
{
  echo "["
  case_json albedo_rgba8_srgb 43 0 4 1 2 '[[0,7,0],[8,7,1],[16,7,2],[24,7,31]]'; echo ","
  case_json albedo_rgba8 37 0 4 1 1 '[[0,7,0],[8,7,1],[16,7,2],[24,7,15]]'; echo ","
  case_json albedo_rgba16f 97 0 8 1 1 '[[0,15,192],[16,15,193],[32,15,194],[48,15,207]]'; echo ","
  case_json albedo_bc1_srgb 134 8 0 128 2 '[[0,63,1]]'; echo ","
  case_json albedo_bc3 137 16 0 130 1 '[[0,63,15],[64,63,0]]'; echo ","
  case_json albedo_bc7_srgb 146 16 0 134 2 '[[0,127,0]]'; echo ","
  case_json normal_bc5 141 16 0 132 1 '[[0,63,0],[64,63,1]]'; echo ","
  case_json normal_bc7 145 16 0 134 1 '[[0,127,0]]'; echo ","
  case_json height_bc4 139 8 0 131 1 '[[0,63,0]]'; echo ","
  case_json height_r16 70 0 2 1 1 '[[0,15,0]]'
  echo "]"
} > "$work/cases.json"
timeout 120 node "$src/python-free-tests/clients/check_ktx2.mjs" "$modules" "$work/cases.json" || fail "ktx-parse"
# The check itself catches a wrong file (a test that could not fail proves nothing): an R16
# file where the BC5 one should be.
cp "$work/height_r16.ktx2" "$work/normal_bc5.ktx2"
if timeout 120 node "$src/python-free-tests/clients/check_ktx2.mjs" "$modules" "$work/cases.json" >/dev/null; then
  fail "check_ktx2.mjs passed a file of the wrong format"
fi
echo "ktx-parse: 10 KTX2 files as expected"
