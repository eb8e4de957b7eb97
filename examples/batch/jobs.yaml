# A batch: every bundled model under two lighting configs (a product), plus two
# hand-written jobs. Paths are relative to this file's folder.
#   shade batch examples/batch/jobs.yaml                  # all jobs, all cores
#   shade batch examples/batch/jobs.yaml --resume         # only what changed
#   shade batch examples/batch/jobs.yaml --shard 0/4      # a quarter of them (see slurm.sh, parallel.sh)
output_dir: ../../out/batch        # default outputs: <output_dir>/<job name>.exr and .png
set: {samples: 4}                  # settings for every job: short names or any config key (image.width: 320)
product:
  scenes: ["../models/*/glTF/*.gltf", "../models/Duck/glTF-Binary/Duck.glb"]
  configs: [../../configs/directional.yaml, ../../configs/three-point.yaml]
jobs:
  - {name: duck-gouraud, scene: ../models/Duck/glTF-Binary/Duck.glb, config: ../../configs/three-point.yaml,
     set: {shading: gouraud, specular: blinn}}
  - {name: duck-flat-gamma, scene: ../models/Duck/glTF-Binary/Duck.glb, config: ../../configs/three-point.yaml,
     set: {shading: flat, transform: "gamma:2.2"}, hdr: ../../out/batch/duck-flat-gamma.exr}
