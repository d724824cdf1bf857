#!/usr/bin/env bash
# Renders docs/engines/img/gltf_threejs.png: samples/painted_metal.json baked with
# --profile gltf --glb, loaded by three.js's GLTFLoader in headless chromium and rendered with
# WebGL (SwiftShader), a room environment and one directional light
# (python-free-tests/clients/threejs_gltf.js, which also checks the material's maps).
# docs/engines/render_gltf_threejs.sh [BUILD_DIR]   (chromium; npm three and playwright-core in BUILD_DIR/npm)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$build/texgraph" bake "$root/samples/painted_metal.json" --size 1024 -q --profile gltf --glb -o "$work/"
TEXGRAPH_NO_EMISSIVE=1 node "$root/python-free-tests/clients/threejs_gltf.js" "$build/npm/node_modules" "$(command -v chromium)" \
  "$work/painted_metal.glb" "$root/docs/engines/img/gltf_threejs.png"
