#!/usr/bin/env bash
# Renders docs/engines/img/gltf_blender.png: samples/painted_metal.json baked with
# --profile gltf, imported by Blender's own glTF importer and rendered with Cycles on the CPU.
# docs/engines/render_gltf_blender.sh [BUILD_DIR]   (Debian's blender and python3-numpy)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$build/texgraph" bake "$root/samples/painted_metal.json" --size 1024 -q --profile gltf -o "$work/"
cat > "$work/render.py" <<'EOF'
import sys
import numpy
if "bool" not in numpy.__dict__:
    numpy.bool = bool  # Debian 12's numpy 1.24 dropped it; Blender 3.4's importer uses it
import bpy
gltf, out = sys.argv[sys.argv.index("--") + 1:]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=gltf)
scene = bpy.context.scene
for o in scene.objects:
    if o.type == "MESH":
        bpy.context.view_layer.objects.active = o
        bpy.ops.object.shade_smooth()
cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
scene.collection.objects.link(cam)
cam.location = (0.0, -3.6, 0.9)  # glTF +Y up is Blender's +Z after import
cam.rotation_euler = (1.33, 0.0, 0.0)
cam.data.lens = 55
scene.camera = cam
sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
sun.data.energy = 4.0
sun.rotation_euler = (0.9, 0.3, 0.6)
scene.collection.objects.link(sun)
world = bpy.data.worlds.new("world")
world.use_nodes = True
world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.35, 0.38, 0.42, 1)
scene.world = world
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = 48
scene.cycles.use_denoising = False  # Debian builds Cycles without OpenImageDenoise
scene.render.resolution_x = scene.render.resolution_y = 384
scene.render.filepath = out
bpy.ops.render.render(write_still=True)
EOF
blender -b --factory-startup --python-exit-code 1 --python "$work/render.py" -- "$work/painted_metal.gltf" \
  "$root/docs/engines/img/gltf_blender.png" >"$work/log" 2>&1 || { tail -20 "$work/log"; exit 1; }
echo "wrote $root/docs/engines/img/gltf_blender.png"
