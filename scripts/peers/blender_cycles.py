"""Renders a glTF model in Blender's Cycles under an equirectangular environment, from
shade's camera, to a linear EXR: the physically based peer of `shade render --brdf gltf`
(scripts/peers/blender_compare.sh runs both and measures them).

Run: blender -b --python scripts/peers/blender_cycles.py -- MODEL ENV.exr OUT.exr W H
        EYE_X EYE_Y EYE_Z TARGET_X TARGET_Y TARGET_Z FOV_Y_DEG SAMPLES

Directions: glTF's (x, y, z) is Blender's (x, -z, y). shade's equirectangular images look
along glTF's -z at their centre column, Blender's along its +x: the environment is turned
-90 degrees about Blender's z to match (docs/lighting.md, "Environment light")."""
import math
import sys

import numpy

numpy.bool = bool  # Blender 3.4's glTF importer still uses numpy.bool, which Debian's numpy removed

import bpy  # noqa: E402
from mathutils import Vector  # noqa: E402

args = sys.argv[sys.argv.index("--") + 1:]
model, env_path, out_path = args[0], args[1], args[2]
width, height = int(args[3]), int(args[4])
eye_gltf = [float(v) for v in args[5:8]]
target_gltf = [float(v) for v in args[8:11]]
fov_y, samples = float(args[11]), int(args[12])


def to_blender(v):
    return Vector((v[0], -v[2], v[1]))


bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
bpy.ops.import_scene.gltf(filepath=model)

world = bpy.data.worlds.new("environment")
scene.world = world
world.use_nodes = True
nodes, links = world.node_tree.nodes, world.node_tree.links
nodes.clear()
coords = nodes.new("ShaderNodeTexCoord")
mapping = nodes.new("ShaderNodeMapping")
mapping.vector_type = "VECTOR"
mapping.inputs["Rotation"].default_value = (0.0, 0.0, math.radians(-90.0))
texture = nodes.new("ShaderNodeTexEnvironment")
texture.image = bpy.data.images.load(env_path)
texture.interpolation = "Linear"
background = nodes.new("ShaderNodeBackground")
output = nodes.new("ShaderNodeOutputWorld")
links.new(coords.outputs["Generated"], mapping.inputs["Vector"])
links.new(mapping.outputs["Vector"], texture.inputs["Vector"])
links.new(texture.outputs["Color"], background.inputs["Color"])
links.new(background.outputs["Background"], output.inputs["Surface"])

camera_data = bpy.data.cameras.new("shade")
camera_data.sensor_fit = "VERTICAL"
camera_data.angle_y = math.radians(fov_y)
camera_data.clip_start = 0.01
camera_data.clip_end = 1000.0
camera = bpy.data.objects.new("shade", camera_data)
scene.collection.objects.link(camera)
eye, target = to_blender(eye_gltf), to_blender(target_gltf)
camera.location = eye
camera.rotation_mode = "QUATERNION"
camera.rotation_quaternion = (target - eye).to_track_quat("-Z", "Y")
scene.camera = camera

scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = samples
scene.cycles.use_denoising = False
scene.cycles.max_bounces = 4
scene.render.resolution_x, scene.render.resolution_y = width, height
scene.render.resolution_percentage = 100
scene.render.film_transparent = False
scene.view_settings.view_transform = "Standard"
scene.render.image_settings.file_format = "OPEN_EXR"
scene.render.image_settings.color_depth = "32"
scene.render.filepath = out_path
bpy.ops.render.render(write_still=True)
