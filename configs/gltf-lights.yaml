# shade lighting config: light the scene with the glTF file's own
# KHR_lights_punctual lights. Schema: configs/shade-config.schema.json.
#
#   shade render scene.glb --config configs/gltf-lights.yaml -o out/scene.exr --display out/scene.png
#
# `shade info scene.glb` lists the file's lights. glTF lights are read as the
# file gives them: color × intensity as the diffuse and specular colour (no
# ambient), point and spot lights with physical inverse-square falloff windowed
# by their `range`, and spot lights with glTF's smooth inner/outer cone.
# shade applies no exposure, so a file whose intensities are in large physical
# units (candela, lux) may render bright; tone it down in the file or with a
# config of your own.
#
# A file without lights renders with only emission and the global ambient
# below, and shade warns "no lights".
#
# No `output` section: the command line names the files. No `camera` section:
# the file's first camera is used if it has one, else a default framing.

image:
  width: 960
  height: 540
  background: [0.02, 0.02, 0.02, 1.0]

shading:
  mode: phong          # flat | gouraud | phong
  specular: blinn      # phong | blinn | blinn-matched | blinn-normalized | none
  local_viewer: true
  two_sided: false

# Global ambient. glTF has no ambient light, so this is the only ambient term.
ambient: [0.1, 0.1, 0.1]

# keep: only the file's lights. The config must then list no lights (a
# `lights` list with any entry is an error). To light with the file's lights
# and extra ones of your own, use `scene_lights: add` and a `lights` list.
scene_lights: keep
