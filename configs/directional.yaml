# shade lighting config: one directional key light.
# Schema: configs/shade-config.schema.json (every key is optional; an unknown
# key, a wrong type or an out-of-range value is an error naming file:line:col).
#
#   shade render scene.glb --config configs/directional.yaml -o out/scene.exr --display out/scene.png
#
# There is no `output` section on purpose: the command line names the files
# (with neither -o nor --display, out/<scene>.exr and out/<scene>.png are written).
#
# There is no `camera` section either: the glTF file's first camera is used if
# it has one, otherwise a default framing that fits the whole scene in view.

# The image: size in pixels and the linear RGBA behind the scene.
image:
  width: 960
  height: 540
  background: [0.02, 0.02, 0.02, 1.0]

# How the lighting equation is evaluated (these are the built-in defaults).
shading:
  mode: phong          # flat | gouraud | phong (per-pixel lighting)
  specular: blinn      # phong | blinn | blinn-matched | blinn-normalized | none
  local_viewer: true   # view vector per pixel (GL_LIGHT_MODEL_LOCAL_VIEWER)
  two_sided: false     # also light back faces (GL_LIGHT_MODEL_TWO_SIDE)

# Global ambient light (GL_LIGHT_MODEL_AMBIENT), times each material's ambient
# colour. Lower than GL's default of 0.2 so the key light models the shape,
# but not zero, so the side facing away from it is not pitch black.
ambient: [0.08, 0.08, 0.08]

# The light. Directions are in world space and say which way the light
# travels: [-1, -1.5, -1] comes from above (+y), right (+x) and front (+z),
# glTF's usual orientation for a model facing the viewer. A directional light
# has no position and no distance falloff, so it suits a scene of any size.
lights:
  - type: directional
    name: key
    direction: [-1, -1.5, -1]
    ambient: [0, 0, 0]         # the light's own ambient term (GL_AMBIENT)
    diffuse: [1.0, 0.96, 0.9]  # slightly warm white (GL_DIFFUSE)
    specular: [1, 1, 1]        # highlight colour (GL_SPECULAR)

# Only this light: any KHR_lights_punctual lights in the glTF file are ignored.
# (auto, the default, would do the same here, because the config has a light.)
scene_lights: replace

# No `materials` overrides: the glTF materials are used as they are.
# threads is left at its default, 0: one worker per hardware thread.
