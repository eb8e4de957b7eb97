# The README's fog pictures: examples/scenes/fog-corridor.gltf through its own
# camera, a low sun and a sky-coloured fog. The fog section here is exp;
# scripts/pictures/fog_modes.sh compares it with a variant per fog mode.
image: {width: 480, height: 270, background: [0.6, 0.65, 0.7, 1], samples: 4}
ambient: [0.15, 0.15, 0.15]
lights:
  - {type: directional, direction: [-0.5, -1.0, -0.6], diffuse: [1.0, 0.95, 0.85], specular: [0.5, 0.5, 0.5]}
fog: {mode: exp, color: [0.6, 0.65, 0.7], density: 0.08, start: 2, end: 30, background: true}
