#!/usr/bin/python3
"""Writes a UV sphere as glTF 2.0 (.gltf + .bin, positions, normals, 32-bit indices):
the whole-process benchmark's large scene (scripts/process_bench.sh).
Usage: /usr/bin/python3 scripts/make_sphere.py OUT.gltf [SEGMENTS]   (224: 99,904 triangles)
"""
import json
import math
import os
import sys

import numpy as np


def sphere(segments, rings):
    theta = np.linspace(0.0, math.pi, rings + 1)[:, None]       # pole to pole
    phi = np.linspace(0.0, 2.0 * math.pi, segments + 1)[None, :]  # seam repeated for clean UVs
    normals = np.stack([np.sin(theta) * np.cos(phi), np.cos(theta) * np.ones_like(phi),
                        np.sin(theta) * np.sin(phi)], axis=-1).reshape(-1, 3).astype(np.float32)
    row = segments + 1
    tris = []
    for r in range(rings):
        a = np.arange(segments) + r * row
        b = a + row
        if r != 0:
            tris.append(np.stack([a, a + 1, b], axis=-1))
        if r != rings - 1:
            tris.append(np.stack([a + 1, b + 1, b], axis=-1))
    return normals, np.concatenate(tris).astype(np.uint32).reshape(-1)


def main():
    out = sys.argv[1]
    segments = int(sys.argv[2]) if len(sys.argv) > 2 else 224
    normals, indices = sphere(segments, segments)
    positions = normals  # unit sphere
    bin_name = os.path.splitext(os.path.basename(out))[0] + ".bin"
    blobs = [positions.tobytes(), normals.tobytes(), indices.tobytes()]
    offsets = np.cumsum([0] + [len(b) for b in blobs[:-1]]).tolist()
    views = [{"buffer": 0, "byteOffset": o, "byteLength": len(b), "target": t}
             for o, b, t in zip(offsets, blobs, [34962, 34962, 34963])]
    n = len(positions)
    gltf = {
        "asset": {"version": "2.0", "generator": "shade scripts/make_sphere.py"},
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0, "name": "sphere"}],
        "materials": [{"name": "shiny", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.3, 0.2, 1.0],
                                                                  "metallicFactor": 0.0, "roughnessFactor": 0.3}}],
        "meshes": [{"name": "sphere", "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "material": 0}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3",
             "min": positions.min(axis=0).tolist(), "max": positions.max(axis=0).tolist()},
            {"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5125, "count": len(indices), "type": "SCALAR"},
        ],
        "bufferViews": views,
        "buffers": [{"uri": bin_name, "byteLength": sum(len(b) for b in blobs)}],
    }
    with open(os.path.join(os.path.dirname(os.path.abspath(out)), bin_name), "wb") as f:
        for b in blobs:
            f.write(b)
    with open(out, "w") as f:
        json.dump(gltf, f)
    print("%s: %d triangles, %d vertices" % (out, len(indices) // 3, n))


if __name__ == "__main__":
    main()
