#!/usr/bin/python3
"""The specular exponent swept on one loaded Duck: each render's specular AOV in a row,
and below them the highlight's area (pixels above half the brightest specular) against
the shininess, from the arrays the renders hand back.
Usage: PYTHONPATH=build/python examples/python/shininess_sweep.py [OUT.png]"""
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import shade  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
out = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "images" / "python-shininess.png"

scene = shade.load(ROOT / "examples" / "models" / "Duck" / "glTF-Binary" / "Duck.glb")
material = scene.info()["materials"][0]["name"]
config = shade.Config.from_file(ROOT / "configs" / "showcase.yaml").set(
    settings={"image.width": 240, "image.height": 180, "output.aovs": ["specular"]})
shininess = [2, 8, 32, 128, 512]
renders = [shade.render(scene, config, specular="phong",
                        settings={"materials": {material: {"specular": [1, 1, 1], "shininess": s}}})
           for s in shininess]
specular = [r.aovs["specular"].mean(axis=2) for r in renders]
peak = max(float(s.max()) for s in specular)
area = [int((s > 0.5 * peak).sum()) for s in specular]

fig = plt.figure(figsize=(10, 4.2))
for i, (s, img) in enumerate(zip(shininess, renders)):
    ax = fig.add_subplot(2, len(shininess), i + 1)
    ax.imshow(img.display())
    ax.set_title(f"shininess {s}", fontsize=9)
    ax.axis("off")
ax = fig.add_subplot(2, 1, 2)
ax.plot(shininess, area, "o-")
ax.set_xscale("log", base=2)
ax.set_xlabel("shininess (Phong exponent)")
ax.set_ylabel("highlight area (pixels)")
ax.grid(True, alpha=0.3)
fig.tight_layout()
out.parent.mkdir(parents=True, exist_ok=True)
fig.savefig(out, dpi=100)
print("highlight area (pixels) by shininess:", json.dumps(dict(zip(map(str, shininess), area))))
print("wrote", out)
