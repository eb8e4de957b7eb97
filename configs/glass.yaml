# The README's transparency pictures: examples/scenes/glass.gltf (three glass
# boxes passing through each other, alphaMode BLEND) through its own camera.
image: {width: 480, height: 320, background: [0.05, 0.05, 0.06, 1], samples: 4}
ambient: [0.2, 0.2, 0.2]
lights:
  - {type: directional, direction: [-0.5, -1.0, -0.6], diffuse: [1, 1, 1], specular: [0.6, 0.6, 0.6]}
transparency: {sort: triangle, blend: over}
