#!/usr/bin/env bash
# Rebakes docs/gallery/ from samples/ (and samples/subgraphs/): each sample's first colour
# output at 256x256, and a contact sheet docs/gallery/samples.png (four to six across, the
# last row full where it can be). Volume samples (samples/*_volume.json) show their middle z
# slice instead: a 256x256x1 stack bake of the box's central sheet (z in
# [0.49, 0.51]), grey copied into R, G, B. The solid textures (list below) also get
# NAME_cuts.png: three orthogonal cuts through a 128^3 bake of the unit box (z = 0.5, y = 0.5,
# x = 0.5), side by side, showing that the pattern runs through the volume. Needs
# build/texgraph (or the binary named by $TEXGRAPH) and oiiotool.
# Usage: docs/make_gallery.sh
set -euo pipefail
cd "$(dirname "$0")/.."
tg=${TEXGRAPH:-build/texgraph}
out=docs/gallery
mkdir -p "$out"
sheet=()
declare -A shown  # sample name -> the output its pictures show
# Sample graphs: samples/*.json and the sub-graph samples (samples/subgraphs/, pictures
# named subgraphs_NAME.png).
sample_name() {
  case "$1" in samples/subgraphs/*) echo "subgraphs_$(basename "$1" .json)" ;; *) basename "$1" .json ;; esac
}
for graph in samples/*.json samples/subgraphs/*.json; do
  name=$(sample_name "$graph")
  # The first output whose node gives a colour: bake every output, keep the sRGB PNGs.
  tmp=$(mktemp -d)
  if [[ "$name" == *_volume ]]; then
    "$tg" bake "$graph" --size 256x256x1 --bounds 0,0,0.49,1,1,0.51 --volume-format stack \
      --bit-depth 8 -o "$tmp/slice.png" --quiet
    oiiotool "$tmp/slice.z0000.png" --ch Y,Y,Y --chnames R,G,B -o "$out/$name.png"
    rm -rf "$tmp"
    sheet+=("$out/$name.png")
    echo "gallery: $out/$name.png"
    continue
  fi
  "$tg" bake "$graph" --size 256 -o "$tmp/{output}.png" --quiet
  first=""
  for f in "$tmp"/*.png; do
    channels=$(oiiotool --info -v "$f" | grep -c "channel list: R, G, B" || true)
    if [ "$channels" -gt 0 ]; then first=$f; break; fi
  done
  [ -n "$first" ] || first=$(ls "$tmp"/*.png | head -n 1)
  cp "$first" "$out/$name.png"
  shown[$name]=$(basename "$first" .png)
  rm -rf "$tmp"
  sheet+=("$out/$name.png")
  echo "gallery: $out/$name.png"
done
# Solid textures: cuts through the volume. The xz cut stacks row 64 of every z slice, the
# yz cut column 64.
for name in marble wood granite clouds; do
  graph=samples/$name.json
  [ -f "$graph" ] || continue
  tmp=$(mktemp -d)
  "$tg" bake "$graph" --size 128x128x128 --volume-format stack --output albedo --bit-depth 8 \
    -o "$tmp/s.png" --quiet
  xz=(); yz=()
  for k in $(seq -f %04g 0 127); do
    xz+=("$tmp/s.z$k.png" --cut 128x1+0+64)
    yz+=("$tmp/s.z$k.png" --cut 1x128+64+0)
  done
  oiiotool "${xz[@]}" --mosaic 1x128 -o "$tmp/xz.png"
  oiiotool "${yz[@]}" --mosaic 128x1 -o "$tmp/yz.png"
  oiiotool "$tmp/s.z0064.png" "$tmp/xz.png" "$tmp/yz.png" --mosaic 3x1 -o "$out/${name}_cuts.png"
  rm -rf "$tmp"
  echo "gallery: $out/${name}_cuts.png"
done

# Columns: of 5, 4, 6 and 3 the first that fills the last row, else the one that leaves the
# fewest cells empty (16 samples: 4x4, not 5x4 with a row of one).
columns_for() {
  local n=$1 best=5 empty=99 c
  for c in 5 4 6 3; do
    local e=$(( (c - n % c) % c ))
    if [ "$e" -lt "$empty" ]; then best=$c; empty=$e; fi
  done
  echo "$best"
}
cols=$(columns_for ${#sheet[@]})
rows=$(( (${#sheet[@]} + cols - 1) / cols ))
oiiotool "${sheet[@]}" --mosaic "${cols}x$rows" -o "$out/samples.png"
echo "gallery: $out/samples.png"

# Every sample drawn on a sphere by texgraph preview (128x128, Phong), showing the output its
# flat picture shows (the first colour output): the solid textures evaluated live at each
# fragment's 3D position (--solid), the others baked into a texture; then a contact sheet of
# them, five across.
spheres=()
for graph in samples/*.json samples/subgraphs/*.json; do
  name=$(sample_name "$graph")
  [[ "$name" == *_volume ]] && continue
  solid=()
  case "$name" in marble | wood | granite | clouds) solid=(--solid) ;; esac
  "$tg" preview --mesh sphere --graph "$graph" --output "${shown[$name]}" "${solid[@]}" --shading phong \
    --texture-size 512 --size 128x128 -o "$out/${name}_sphere.png" -q
  spheres+=("$out/${name}_sphere.png")
done
cols=$(columns_for ${#spheres[@]})
rows=$(( (${#spheres[@]} + cols - 1) / cols ))
oiiotool "${spheres[@]}" --mosaic "${cols}x$rows" -o "$out/samples_on_spheres.png"
echo "gallery: ${#spheres[@]} spheres and $out/samples_on_spheres.png"

# The node reference's pictures (docs/nodes.md): each node with its defaults, 96x96, from
# `texgraph nodes --example TYPE`. Float outputs are stretched from their minimum (black) to
# their maximum (white); colour outputs are shown as baked (sRGB).
mkdir -p "$out/nodes"
rm -f "$out"/nodes/*.png
for type in $("$tg" nodes | grep -oE '^[a-z0-9_]+ \(' | tr -d ' ('); do
  tmp=$(mktemp -d)
  if ! "$tg" nodes --example "$type" > "$tmp/g.json" 2>/dev/null; then
    rm -rf "$tmp"
    continue
  fi
  "$tg" bake "$tmp/g.json" --size 96 --bit-depth float -o "$tmp/n.exr" --quiet
  if oiiotool --info -v "$tmp/n.exr" | grep -q "channel list: R, G, B"; then
    "$tg" bake "$tmp/g.json" --size 96 -o "$out/nodes/$type.png" --quiet
  else
    lo=$(oiiotool --stats "$tmp/n.exr" | awk '/Stats Min:/ {print $3; exit}')
    hi=$(oiiotool --stats "$tmp/n.exr" | awk '/Stats Max:/ {print $3; exit}')
    if awk -v a="$lo" -v b="$hi" 'BEGIN {exit !(b - a > 1e-6)}'; then
      oiiotool "$tmp/n.exr" --contrast:black="$lo":white="$hi":clamp=1 -d uint8 -o "$out/nodes/$type.png"
    else
      oiiotool "$tmp/n.exr" --clamp:min=0:max=1 -d uint8 -o "$out/nodes/$type.png"
    fi
  fi
  rm -rf "$tmp"
done
echo "gallery: $(ls "$out"/nodes/*.png | wc -l) node pictures in $out/nodes/"

# Mip levels: level 3 of a 512x512 bake of marble, filtered (box) beside re-baked, each
# enlarged to 128x128 with nearest-neighbour so the texels show (docs/mipmaps.md).
tmp=$(mktemp -d)
"$tg" bake samples/marble.json --size 512 --output albedo -o "$tmp/filter.png" --mips --quiet
"$tg" bake samples/marble.json --size 512 --output albedo -o "$tmp/rebake.png" --mips \
  --mip-mode rebake --quiet
for mode in filter rebake; do
  oiiotool "$tmp/$mode.mip3.png" --resize:filter=box 128x128 -o "$tmp/$mode.big.png"
done
oiiotool "$tmp/filter.big.png" "$tmp/rebake.big.png" --mosaic 2x1 -o "$out/mip_filter_vs_rebake.png"
rm -rf "$tmp"
echo "gallery: $out/mip_filter_vs_rebake.png"

# docs/preview.md's pictures whose commands it gives (192x192 thumbnails unless it says
# otherwise); the sample sky is rebaked first (samples/env/make_sky.sh). The two planes
# (perspective-correct or not) and the bump sphere are drawn by hand and left as they are.
TEXGRAPH="$tg" samples/env/make_sky.sh > /dev/null
pv=$out/preview
tmp=$(mktemp -d)
"$tg" bake samples/ridged_heightmap.json --output height -o "$tmp/h.png" --quiet
"$tg" preview --mesh sphere --graph samples/marble.json --size 192x192 -o "$pv/sphere_marble.png" -q
"$tg" preview --mesh cube --graph samples/wood.json --solid --camera-pos 2.2,1.8,3 --size 192x192 \
  -o "$pv/cube_solid_wood.png" -q
"$tg" preview --mesh torus --graph samples/tiles.json --shadows --camera-pos 0,1.9,2.7 --size 192x192 \
  -o "$pv/torus_shadows.png" -q
"$tg" preview --mesh sphere --env-cube "samples/env/sky_{face}.png" --reflect 0.85 --size 192x192 \
  -o "$pv/sphere_env_cube.png" -q
"$tg" preview --mesh sphere --height-map "$tmp/h.png" --displace 0.15 --shadows --size 192x192 \
  -o "$pv/sphere_displace.png" -q
"$tg" preview --mesh torus --graph samples/tiles.json --height-map "$tmp/h.png" --bump 0.01 --shadows \
  --env-cube "samples/env/sky_{face}.png" --reflect 0.3 --anisotropy 8 --camera-pos 0,2.4,3.9 \
  --size 256x256 -o "$pv/everything.png" -q
"$tg" preview --mesh sphere --graph samples/stone_material.json --env-cube "samples/env/sky_{face}.png" \
  --texture-size 512 --subdivide 1 --light-dir -0.5,-0.6,-1 --size 256x256 -o "$pv/sphere_pbr_stone.png" -q
rm -rf "$tmp"
echo "gallery: the pictures of docs/preview.md in $pv/"
