#!/usr/bin/python3
"""The lecture's gamma experiment from one render: the same linear pixels displayed
through the sRGB curve, a pure gamma 2.2 and no correction at all, side by side, with
a row of each image's codes plotted against the linear values they came from.
Usage: PYTHONPATH=build/python examples/python/gamma_experiment.py [OUT.png]"""
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import shade  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
out = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "images" / "python-gamma.png"

scene = shade.load(ROOT / "examples" / "models" / "Duck" / "glTF-Binary" / "Duck.glb")
img = shade.render(scene, shade.Config.from_file(ROOT / "configs" / "showcase.yaml"),
                   settings={"image.width": 320, "image.height": 240})  # rendered once
transforms = {"srgb": "sRGB", "gamma:2.2": "gamma 2.2", "none": "no correction"}
shown = {t: img.display(transform=t, dither=False) for t in transforms}

fig, axes = plt.subplots(2, 3, figsize=(10, 6), gridspec_kw={"height_ratios": [3, 2]})
linear = img.rgba[..., 0].ravel()
for ax, (t, label) in zip(axes[0], transforms.items()):
    ax.imshow(shown[t])
    ax.set_title(label)
    ax.axis("off")
for ax, t in zip(axes[1], transforms):
    codes = shown[t][..., 0].ravel()
    covered = img.rgba[..., 3].ravel() == 1
    ax.plot(linear[covered], codes[covered], ",", alpha=0.5)
    ax.set_xlabel("linear red (rendered)")
    ax.set_ylabel("8-bit code")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 255)
fig.tight_layout()
out.parent.mkdir(parents=True, exist_ok=True)
fig.savefig(out, dpi=100)
print("mean red code by transform:", json.dumps({t: round(float(shown[t][..., 0].mean()), 2) for t in transforms}))
print("wrote", out)
