# Fog in front of the Duck: exp fog seen from the default framing camera.
# Try mode: linear (start/end), exp2, or height (falloff/base) to compare.
camera: {frame_scene: true}
lights:
  - {type: directional, direction: [-0.6, -0.5, -1.0], diffuse: [1.0, 0.95, 0.85], specular: [1, 1, 1]}
fog: {mode: exp, color: [0.6, 0.65, 0.7], density: 0.15, start: 2, end: 20, coordinate: eye_z}
