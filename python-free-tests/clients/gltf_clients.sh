#!/usr/bin/env bash
# glTF material documents opened by real clients: the Khronos glTF-Validator (npm
# gltf-validator: zero errors and zero warnings), Blender's own glTF importer (each
# texture wired to the matching Principled BSDF input, with its colour space) and three.js
# (npm three) in headless chromium (each map on its MeshStandardMaterial slot, rendered).
# gltf_clients.sh BUILD_DIR SOURCE_DIR [validator|blender|threejs]
# Exit 77 (CTest: skipped) only when the client is not installed: node and
# BUILD_DIR/npm/node_modules/gltf-validator (.ci/run installs it), or blender and its numpy,
# or chromium with BUILD_DIR/npm/node_modules/three and playwright-core.
set -uo pipefail
build=$1 src=$2 which=${3:-validator}
texgraph=$build/texgraph
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# Every map the material wires (albedo, normal, ORM, emissive), as .gltf and .glb, on the
# sphere; and on the plane with only some maps (no ORM: metallic and roughness factors).
"$texgraph" bake "$src/python-free-tests/clients/full_material.json" --size 64 --profile gltf --name rock \
  --glb -q -o "$work/sphere/" || fail "bake (sphere)"
cat > "$work/partial.json" <<'EOF'
{"texgraph": 1, "nodes": {"n": {"type": "perlin", "frequency": 4},
 "c": {"type": "ramp", "input": "n", "stops": [[0, [0.1, 0.2, 0.3]], [1, [0.9, 0.8, 0.7]]]},
 "nm": {"type": "normal_from_height", "input": "n"}},
 "outputs": {"albedo": "c", "normal": "nm"}}
EOF
"$texgraph" bake "$work/partial.json" --size 32 --profile gltf --name flat --preview-mesh plane --glb -q \
  -o "$work/plane/textures/{output}.png" || fail "bake (plane)"

case $which in
validator)
  modules=$build/npm/node_modules
  if ! command -v node >/dev/null || [ ! -d "$modules/gltf-validator" ]; then
    echo "SKIPPED: node or $modules/gltf-validator is not installed (npm install --prefix $build/npm gltf-validator)"
    exit 77
  fi
  timeout 120 node "$src/python-free-tests/clients/validate_gltf.js" "$modules" \
    "$work/sphere/rock.gltf" "$work/sphere/rock.glb" "$work/plane/textures/flat.gltf" \
    "$work/plane/textures/flat.glb" || fail "glTF-Validator"
  # The validator itself catches a broken reference (a test that could not fail proves nothing).
  mv "$work/sphere/rock_normal.png" "$work/sphere/moved.png"
  if timeout 120 node "$src/python-free-tests/clients/validate_gltf.js" "$modules" "$work/sphere/rock.gltf" >/dev/null; then
    fail "the validator passed a glTF whose normal map is missing"
  fi
  echo "glTF-Validator: 0 errors, 0 warnings"
  ;;
blender)
  if ! command -v blender >/dev/null ||
    ! timeout 60 blender -b --factory-startup --python-exit-code 1 --python-expr 'import numpy' >/dev/null 2>&1; then
    echo "SKIPPED: blender or python3-numpy (which Blender's glTF importer needs) is not installed"
    exit 77
  fi
  # Blender runs this inside itself (its own Python; the tests need none): import the file,
  # follow each Principled BSDF input back to its image, check the file, the node it passes
  # (Separate Color's channel, Normal Map) and the image's colour space.
  cat > "$work/check.py" <<'EOF'
import os, sys
import numpy
if "bool" not in numpy.__dict__:
    numpy.bool = bool  # Debian 12's numpy 1.24 dropped it; Blender 3.4's importer uses it
import bpy

args = sys.argv[sys.argv.index("--") + 1:]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=args[0])
failures = []
mats = [m for m in bpy.data.materials if m.use_nodes]
if len(mats) != 1:
    print("FAIL: expected one material, got %d" % len(mats))
    sys.exit(1)
bsdf = next(n for n in mats[0].node_tree.nodes if n.type == "BSDF_PRINCIPLED")

def source(socket, path=()):
    if not socket.is_linked:
        return None, path
    link = socket.links[0]
    path = path + ("%s.%s" % (link.from_node.type, link.from_socket.name),)
    if link.from_node.type == "TEX_IMAGE":
        return link.from_node, path
    for s in link.from_node.inputs:
        found, p = source(s, path)
        if found:
            return found, p
    return None, path

for arg in args[1:]:
    socket, want = arg.split("=", 1)
    file, via, space = want.split(":")
    node, path = source(bsdf.inputs[socket])
    got = os.path.basename(node.image.filepath) if node else None
    got_space = node.image.colorspace_settings.name if node else None
    print("%s <- %s via %s (%s)" % (socket, got, " <- ".join(path), got_space))
    if file == "-":
        if node:
            failures.append("%s: expected no texture, got %s" % (socket, got))
        continue
    if got != file:
        failures.append("%s: expected %s, got %s" % (socket, file, got))
    elif via and via not in path:
        failures.append("%s: expected through %s, got %s" % (socket, via, path))
    elif got_space != space:
        failures.append("%s: expected colour space %s, got %s" % (socket, space, got_space))
# Factors where no texture is wired.
for socket, value in [("Metallic", 0.0), ("Roughness", 0.5)] if "Metallic=-::" in args else []:
    v = bsdf.inputs[socket].default_value
    print("%s = %g" % (socket, v))
    if abs(v - value) > 1e-6:
        failures.append("%s: expected %g, got %g" % (socket, value, v))
meshes = [o for o in bpy.data.objects if o.type == "MESH"]
if len(meshes) != 1 or not meshes[0].data.uv_layers:
    failures.append("expected one mesh with a uv map")
for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
EOF
  orm=rock_occlusionRoughnessMetallic.png
  for f in rock.gltf rock.glb; do
    timeout 120 blender -b --factory-startup --python-exit-code 1 --python "$work/check.py" -- "$work/sphere/$f" \
      "Base Color=rock_baseColor.png::sRGB" \
      "Roughness=$orm:SEPARATE_COLOR.Green:Non-Color" \
      "Metallic=$orm:SEPARATE_COLOR.Blue:Non-Color" \
      "Normal=rock_normal.png:NORMAL_MAP.Normal:Non-Color" \
      "Emission=rock_emissive.png::sRGB" >"$work/blender.log" 2>&1
    rc=$?
    grep -E '<-|FAIL|Error|=' "$work/blender.log" | grep -v '^Blender\|Read prefs'
    [ $rc -eq 0 ] || fail "Blender import of $f (exit $rc)"
  done
  timeout 120 blender -b --factory-startup --python-exit-code 1 --python "$work/check.py" -- \
    "$work/plane/textures/flat.gltf" "Base Color=flat_baseColor.png::sRGB" "Metallic=-::" "Roughness=-::" \
    "Normal=flat_normal.png:NORMAL_MAP.Normal:Non-Color" "Emission=-::" >"$work/blender.log" 2>&1
  rc=$?
  grep -E '<-|FAIL|Error| = ' "$work/blender.log" | grep -v '^Blender\|Read prefs'
  [ $rc -eq 0 ] || fail "Blender import of flat.gltf (exit $rc)"
  echo "Blender: every texture on its Principled BSDF input"
  ;;
threejs)
  modules=$build/npm/node_modules
  browser=$(command -v chromium || command -v chromium-browser || true)
  if [ -z "$browser" ] || ! command -v node >/dev/null || [ ! -d "$modules/three" ] ||
    [ ! -d "$modules/playwright-core" ]; then
    echo "SKIPPED: chromium, node or $modules/three and playwright-core are not installed"
    exit 77
  fi
  for f in sphere/rock.gltf sphere/rock.glb; do
    timeout 150 node "$src/python-free-tests/clients/threejs_gltf.js" "$modules" "$browser" "$work/$f" ||
      fail "three.js: $f"
  done
  echo "three.js: every map on its MeshStandardMaterial slot, rendered"
  ;;
*) fail "unknown client $which" ;;
esac
