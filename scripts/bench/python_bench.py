#!/usr/bin/python3
"""100 renders of the Duck at 160x120 with a light moving round it: from one scene
loaded once in Python (`import shade`, arrays in memory), and as 100 `shade render`
processes (each loading the scene and writing its EXR and PNG). Prints both times
and their ratio, measured in this one run so the machine's noise cancels.
Usage: PYTHONPATH=build/python scripts/bench/python_bench.py [--frames N] [--shade PATH]"""
import argparse
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "build" / "python"))
import shade  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--frames", type=int, default=100)
parser.add_argument("--shade", default=str(ROOT / "build" / "bin" / "shade"))
args = parser.parse_args()
duck = ROOT / "examples" / "models" / "Duck" / "glTF-Binary" / "Duck.glb"


def light(i):
    a = 2 * math.pi * i / args.frames
    return [round(3 * math.cos(a), 6), 2.0, round(3 * math.sin(a), 6)]


start = time.perf_counter()
scene = shade.load(duck)
config = shade.Config.from_dict({"image": {"width": 160, "height": 120}})
means = []
for i in range(args.frames):
    img = shade.render(scene, config, settings={"lights": [{"type": "point", "position": light(i)}]})
    means.append(float(img.rgba.mean()))
python_s = time.perf_counter() - start

with tempfile.TemporaryDirectory() as out:
    start = time.perf_counter()
    for i in range(args.frames):
        p = light(i)
        subprocess.run([args.shade, "render", str(duck), "-q", "--width", "160", "--height", "120", "--set",
                        f"lights=[{{type: point, position: [{p[0]}, {p[1]}, {p[2]}]}}]",
                        "-o", os.path.join(out, f"f{i}.exr"), "--display", os.path.join(out, f"f{i}.png")],
                       check=True)
    cli_s = time.perf_counter() - start

print(f"{args.frames} renders, Duck 160x120, a moving point light")
print(f"  one loaded scene (import shade): {python_s * 1000:8.1f} ms  ({python_s * 1000 / args.frames:.2f} ms a frame)")
print(f"  {args.frames} shade render processes:   {cli_s * 1000:8.1f} ms  ({cli_s * 1000 / args.frames:.2f} ms a frame)")
print(f"  ratio python / processes: {python_s / cli_s:.3f} ({cli_s / python_s:.1f}x faster)")
print(f"  (image means vary with the light: {min(means):.4f} .. {max(means):.4f})")
