"""Checks a crowd glTF export in Blender, headless, and renders one frame of it:

    blender -b --python-exit-code 1 --python scripts/blender_check.py -- \
        EXPORT.glb WORLD.json FRAME RENDER.png [DISTANCE HEIGHT]

The .glb is imported with Blender's own glTF importer; at frames 0, FRAME and the last of
WORLD.json (what `crowd export --world-json` wrote), each listed agent's joint positions in
Blender match crowd's within 1e-3 m (Blender is Z up: crowd's (x, y, z) is its (x, -z, y)).
Then frame FRAME is rendered with Cycles from crowd's camera (orbit 30 degrees, DISTANCE m
away and HEIGHT m up, 40 and 22 by default as for the plaza, 50 degree vertical field of view,
looking at the origin) into RENDER.png.
"""
import json
import math
import sys

import numpy

# Debian's Blender 3.4 glTF importer still says numpy.bool, which numpy 1.24 removed.
if not hasattr(numpy, "bool"):
    numpy.bool = numpy.bool_

import bpy
from mathutils import Vector

args = sys.argv[sys.argv.index("--") + 1:]
export_path, world_path, render_frame, render_path = args[:4]
render_frame = int(render_frame)
distance, height = (float(v) for v in args[4:6]) if len(args) >= 6 else (40.0, 22.0)
world = json.load(open(world_path))
fps = round(1.0 / (world["frames"][1]["time"] - world["frames"][0]["time"]))

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.fps = fps
bpy.ops.import_scene.gltf(filepath=export_path)
objects = {o.name: o for o in bpy.data.objects}
# Joints of a skinned agent become an armature's bones, the others empties.
bones = {b.name: (o, b) for o in bpy.data.objects if o.type == "ARMATURE" for b in o.pose.bones}
print(f"blender     imported {len(objects)} objects ({len(bones)} bones), scene frames {scene.frame_start}..{scene.frame_end} at {fps} fps")

def blender_point(p):
    return Vector((p[0], -p[2], p[1]))

worst = 0.0
missing = []
last = len(world["frames"]) - 1
for f in sorted({0, render_frame, last}):
    # The importer puts the glTF time t at frame t * fps (frame 0 is the first sample).
    scene.frame_set(f)
    bpy.context.view_layer.update()
    for agent, joints in zip(world["agents"], world["frames"][f]["agents"]):
        for name, m in zip(world["joints"], joints):
            key = f"agent {agent} {name}"
            if key in objects:
                at = objects[key].matrix_world.translation
            elif key in bones:
                armature, bone = bones[key]
                at = armature.matrix_world @ bone.head
            else:
                missing.append(key)
                continue
            worst = max(worst, (at - blender_point(m[12:15])).length)
ok = worst <= 1e-3 and not missing
print(f"blender     {len(world['agents'])} agents x {len(world['joints'])} joints at frames 0, {render_frame}, {last}: worst {worst:.2e} m ({'ok' if ok else 'FAILED'}){'; missing ' + ', '.join(missing[:5]) if missing else ''}")

scene.frame_set(render_frame)
camera = bpy.data.cameras.new("crowd camera")
camera.sensor_fit = "VERTICAL"
camera.angle_y = math.radians(50.0)
eye = bpy.data.objects.new("crowd camera", camera)
scene.collection.objects.link(eye)
orbit = math.radians(30.0)
eye.location = blender_point((math.sin(orbit) * distance, height, math.cos(orbit) * distance))
eye.rotation_euler = (Vector((0, 0, 0)) - eye.location).to_track_quat("-Z", "Y").to_euler()
scene.camera = eye
sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
sun.data.energy = 2.5
sun.rotation_euler = (math.radians(40), 0, math.radians(30))
scene.collection.objects.link(sun)
scene.world = bpy.data.worlds.new("sky")
scene.world.color = (0.55, 0.7, 0.9)
# Standard, not Filmic: colours as crowd shows them.
scene.view_settings.view_transform = "Standard"
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = 16
scene.cycles.use_denoising = False
scene.render.resolution_x, scene.render.resolution_y = 640, 360
scene.render.filepath = render_path
bpy.ops.render.render(write_still=True)
print(f"render      {render_path}")
sys.exit(0 if ok else 1)
