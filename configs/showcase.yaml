# The picture in the README: the Duck framed from the front, a warm key light
# with a strong highlight and a cool fill, so flat / Gouraud / Phong shading and
# Phong / Blinn highlights differ visibly.
image:
  width: 480
  height: 360
  background: [0.02, 0.02, 0.025, 1]
  samples: 4
camera:
  frame_scene: true
  fov_y: 30
ambient: [0.08, 0.08, 0.08]
lights:
  - {name: key, type: directional, direction: [-0.6, -0.5, -1.0], diffuse: [1.0, 0.95, 0.85], specular: [1, 1, 1]}
  - {name: fill, type: point, position: [-3, 2, 3], color: [0.35, 0.4, 0.55],
     attenuation: {constant: 1, linear: 0, quadratic: 0}}
materials:
  blinn3-fx: {specular: [0.6, 0.6, 0.6], shininess: 24}
