#!/usr/bin/python3
"""A turntable of the Duck from one loaded scene: shade.orbit gives the views that
`shade render --orbit` renders, each frame is rendered in memory, and the frames are
laid out as a contact sheet with numpy.
Usage: PYTHONPATH=build/python examples/python/turntable.py [OUT.png] [FRAMES]"""
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import shade  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
out = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "images" / "python-turntable.png"
frames = int(sys.argv[2]) if len(sys.argv) > 2 else 12

scene = shade.load(ROOT / "examples" / "models" / "Duck" / "glTF-Binary" / "Duck.glb")
config = shade.Config.from_file(ROOT / "configs" / "showcase.yaml").set(
    settings={"image.width": 160, "image.height": 120})
views = shade.orbit(scene, config, frames=frames)
images = [shade.render(scene, config, settings=view).display() for view in views]
columns = min(frames, 6)
rows = [np.concatenate(images[i:i + columns], axis=1) for i in range(0, frames, columns)]
rows[-1] = np.pad(rows[-1], ((0, 0), (0, rows[0].shape[1] - rows[-1].shape[1]), (0, 0)))
sheet = np.concatenate(rows, axis=0)
out.parent.mkdir(parents=True, exist_ok=True)
plt.imsave(out, sheet)
print(f"{frames} frames, eye of frame 1 {views[1]['camera']['eye']}; wrote {out}")
