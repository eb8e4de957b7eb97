# shade lighting config: a classic three-point rig (key, fill, rim).
# The same rig as JSON: configs/three-point.json.
# Schema: configs/shade-config.schema.json.
#
#   shade render scene.glb --config configs/three-point.yaml -o out/scene.exr --display out/scene.png
#
# No `output` section: the command line names the files. No `camera` section:
# the glTF file's first camera is used if it has one, else a default framing.
#
# Positions and directions are in world space (glTF: +y up, a model usually
# faces +z). The positional lights assume a model of a few units around the
# origin; for a much larger or smaller scene, scale their positions (and the
# fill's attenuation) to match.

image:
  width: 960
  height: 540
  background: [0.02, 0.02, 0.02, 1.0]

shading:
  mode: phong          # flat | gouraud | phong
  specular: blinn      # phong | blinn | blinn-matched | blinn-normalized | none
  local_viewer: true
  two_sided: false

# A little global ambient so no side is completely black; the fill light does
# most of the work of lifting the shadows.
ambient: [0.05, 0.05, 0.05]

lights:
  # Key: the main light, a spot above, right and in front of the model, aimed
  # at the origin. OpenGL cone: `cutoff` is the half angle in degrees (0 to 90,
  # or 180 for none) and `exponent` concentrates the light towards the axis.
  # No attenuation is given, so it does not fall off with distance (GL's default).
  - type: spot
    name: key
    position: [3, 4, 4]
    direction: [-3, -4, -4]      # from the position towards the origin
    diffuse: [1.0, 0.95, 0.85]   # warm
    specular: [1, 1, 1]
    spot: {exponent: 8, cutoff: 35}

  # Fill: a dimmer, cooler point light on the other side and lower, which
  # softens the key's shadows. Polynomial (GL) attenuation,
  # 1 / (constant + linear·d + quadratic·d²): about 0.55 at its ~5 units from
  # the origin. No specular, so it adds no second highlight.
  - type: point
    name: fill
    position: [-4, 1.5, 3]
    diffuse: [0.45, 0.5, 0.6]
    specular: [0, 0, 0]
    falloff: polynomial          # the default; needed for `attenuation`
    attenuation: {constant: 1, linear: 0.05, quadratic: 0.02}

  # Rim (back) light: a directional light from behind and above, travelling
  # towards +z and down, that outlines the silhouette.
  - type: directional
    name: rim
    direction: [0, -1, 1.5]
    diffuse: [0.6, 0.6, 0.6]
    specular: [0.8, 0.8, 0.8]

# Only these three lights; the glTF file's own lights (if any) are ignored.
scene_lights: replace
