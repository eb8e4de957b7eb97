image:   {width: 960, height: 540, background: [0.02, 0.02, 0.02, 1.0]}
camera:  {eye: [0, 1, 4], target: [0, 0, 0], up: [0, 1, 0], fov_y: 45, near: 0.1, far: 100}
shading: {mode: phong, specular: blinn, local_viewer: true, two_sided: false}   # mode: flat|gouraud|phong
ambient: [0.1, 0.1, 0.1]                                                         # global ambient
lights:
  - {type: directional, direction: [-1, -1, -1], ambient: [0, 0, 0], diffuse: [1, 1, 1], specular: [1, 1, 1]}
  - {type: point, position: [2, 3, 2], diffuse: [1, 0.9, 0.8], specular: [1, 1, 1],
     attenuation: {constant: 1, linear: 0.1, quadratic: 0.02}}
  - {type: spot, position: [0, 4, 0], direction: [0, -1, 0], diffuse: [1, 1, 1], spot: {exponent: 20, cutoff: 30}}
materials:                                                                       # overrides by glTF material name
  "Material.001": {ambient: [0.2, 0.2, 0.2], diffuse: [0.8, 0.2, 0.2], specular: [1, 1, 1], emission: [0, 0, 0], shininess: 64}
output:  {hdr: out/render.exr, display: out/render.png, transform: srgb}
