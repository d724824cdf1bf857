#!/usr/bin/env bash
# Bakes the sample sky cube map samples/env/sky_{face}.png (128x128 each) from
# samples/env/sky.json: one bake per face, the face's turn given by --set rx, ry.
# Needs build/texgraph (or the binary named by $TEXGRAPH).
# Usage: samples/env/make_sky.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
tg=${TEXGRAPH:-build/texgraph}
# face, turn about x, turn about y: the transform maps the face's plane onto the cube face
# that OpenGL's table gives it (docs/preview.md, Environment maps).
while read -r face rx ry; do
  "$tg" bake samples/env/sky.json --set rx="$rx" --set ry="$ry" --size 128 \
    -o "samples/env/sky_$face.png" --quiet
  echo "sky: samples/env/sky_$face.png"
done <<'FACES'
px 0 -90
nx 0 90
py -90 0
ny 90 0
pz 0 0
nz 0 180
FACES
