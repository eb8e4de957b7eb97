#!/usr/bin/python3
"""Writes the generated example scenes in examples/scenes/ (small glTF files with
their buffers embedded as data URIs):
  fog-corridor.gltf  a ground plane with cubes receding into the distance
  glass.gltf         intersecting transparent boxes and quads (alphaMode BLEND)
Run: /usr/bin/python3 scripts/make_scenes.py
"""
import base64
import json
import os
import struct

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples", "scenes")


class Builder:
    def __init__(self):
        self.data = bytearray()
        self.g = {"asset": {"version": "2.0", "generator": "shade scripts/make_scenes.py"},
                  "scene": 0, "scenes": [{"nodes": []}], "nodes": [], "meshes": [], "materials": [],
                  "accessors": [], "bufferViews": [], "buffers": []}

    def _view(self, blob, target):
        while len(self.data) % 4:
            self.data.append(0)
        self.g["bufferViews"].append({"buffer": 0, "byteOffset": len(self.data), "byteLength": len(blob), "target": target})
        self.data += blob
        return len(self.g["bufferViews"]) - 1

    def _accessor(self, values, kind, component):
        n = {"VEC3": 3, "SCALAR": 1}[kind]
        fmt = "f" if component == 5126 else "I"
        blob = struct.pack("<%d%s" % (len(values), fmt), *values)
        view = self._view(blob, 34962 if component == 5126 else 34963)
        acc = {"bufferView": view, "componentType": component, "count": len(values) // n, "type": kind}
        if kind == "VEC3":
            acc["min"] = [min(values[i::3]) for i in range(3)]
            acc["max"] = [max(values[i::3]) for i in range(3)]
        self.g["accessors"].append(acc)
        return len(self.g["accessors"]) - 1

    def mesh(self, name, positions, normals, indices, material):
        p = self._accessor(positions, "VEC3", 5126)
        n = self._accessor(normals, "VEC3", 5126)
        i = self._accessor(indices, "SCALAR", 5125)
        self.g["meshes"].append({"name": name, "primitives": [{"attributes": {"POSITION": p, "NORMAL": n}, "indices": i, "material": material}]})
        return len(self.g["meshes"]) - 1

    def material(self, name, rgba, metallic=0.0, roughness=0.5, blend=False, double_sided=False):
        m = {"name": name, "pbrMetallicRoughness": {"baseColorFactor": rgba, "metallicFactor": metallic, "roughnessFactor": roughness}}
        if blend:
            m["alphaMode"] = "BLEND"
        if double_sided:
            m["doubleSided"] = True
        self.g["materials"].append(m)
        return len(self.g["materials"]) - 1

    def node(self, name, mesh=None, translation=None, scale=None, camera=None, rotation=None):
        n = {"name": name}
        if mesh is not None:
            n["mesh"] = mesh
        if camera is not None:
            n["camera"] = camera
        if translation:
            n["translation"] = translation
        if scale:
            n["scale"] = scale
        if rotation:
            n["rotation"] = rotation
        self.g["nodes"].append(n)
        self.g["scenes"][0]["nodes"].append(len(self.g["nodes"]) - 1)

    def write(self, name):
        self.g["buffers"] = [{"byteLength": len(self.data),
                              "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(self.data)).decode()}]
        with open(os.path.join(OUT, name), "w") as f:
            json.dump(self.g, f, indent=1)
        print("wrote", os.path.relpath(os.path.join(OUT, name)))


def cube():
    """A unit cube centred at 0, 24 vertices with face normals, counter-clockwise outside."""
    faces = [((1, 0, 0), (0, 1, 0), (0, 0, 1)), ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
             ((0, 1, 0), (0, 0, 1), (1, 0, 0)), ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
             ((0, 0, 1), (1, 0, 0), (0, 1, 0)), ((0, 0, -1), (0, 1, 0), (1, 0, 0))]
    pos, nor, idx = [], [], []
    for n, u, v in faces:
        base = len(pos) // 3
        for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            pos += [0.5 * (n[k] + su * u[k] + sv * v[k]) for k in range(3)]
            nor += list(n)
        idx += [base, base + 1, base + 2, base, base + 2, base + 3]
    return pos, nor, idx


def quad(size=1.0):
    """A square in the z = 0 plane facing +z."""
    h = size / 2
    return [-h, -h, 0, h, -h, 0, h, h, 0, -h, h, 0], [0, 0, 1] * 4, [0, 1, 2, 0, 2, 3]


def fog_corridor():
    b = Builder()
    ground = b.material("Ground", [0.55, 0.55, 0.5, 1.0], roughness=0.9)
    colours = [[0.8, 0.25, 0.2, 1], [0.25, 0.6, 0.85, 1], [0.9, 0.75, 0.2, 1], [0.3, 0.75, 0.35, 1]]
    mats = [b.material("Cube%d" % i, c, roughness=0.4) for i, c in enumerate(colours)]
    p, n, i = quad(1.0)
    plane = b.mesh("ground", p, n, i, ground)
    cubes = [b.mesh("cube%d" % k, *cube(), mats[k]) for k in range(4)]
    b.node("ground", plane, translation=[0, 0, -15], scale=[16, 40, 1], rotation=[-0.7071068, 0, 0, 0.7071068])
    for k in range(8):
        b.node("cube%d" % k, cubes[k % 4], translation=[-2.2 if k % 2 else 2.2, 0.75, -3.5 * k], scale=[1.5, 1.5, 1.5])
    b.g["cameras"] = [{"name": "corridor", "type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1, "zfar": 200}}]
    b.node("camera", camera=0, translation=[0, 2.2, 6], rotation=[-0.0871557, 0, 0, 0.9961947])
    b.write("fog-corridor.gltf")


def glass():
    b = Builder()
    floor = b.material("Floor", [0.8, 0.8, 0.8, 1.0], roughness=0.8)
    red = b.material("RedGlass", [0.9, 0.15, 0.1, 0.5], roughness=0.2, blend=True, double_sided=True)
    green = b.material("GreenGlass", [0.1, 0.8, 0.2, 0.5], roughness=0.2, blend=True, double_sided=True)
    blue = b.material("BlueGlass", [0.15, 0.3, 0.9, 0.5], roughness=0.2, blend=True, double_sided=True)
    p, n, i = quad(1.0)
    b.node("floor", b.mesh("floor", p, n, i, floor), translation=[0, -0.01, 0], scale=[8, 8, 1], rotation=[-0.7071068, 0, 0, 0.7071068])
    # Three boxes that pass through each other: no single order of whole objects is right.
    b.node("red", b.mesh("red", *cube(), red), translation=[-0.45, 0.75, 0.1], scale=[1.6, 1.5, 0.5], rotation=[0, 0.2588190, 0, 0.9659258])
    b.node("green", b.mesh("green", *cube(), green), translation=[0.4, 0.75, 0.0], scale=[1.6, 1.5, 0.5], rotation=[0, -0.3826834, 0, 0.9238795])
    b.node("blue", b.mesh("blue", *cube(), blue), translation=[0.0, 1.2, 0.3], scale=[0.6, 0.6, 1.8])
    b.g["cameras"] = [{"name": "front", "type": "perspective", "perspective": {"yfov": 0.6, "znear": 0.1, "zfar": 50}}]
    b.node("camera", camera=0, translation=[0.3, 2.2, 5.0], rotation=[-0.1736482, 0, 0, 0.9848078])
    b.write("glass.gltf")


if __name__ == "__main__":
    os.makedirs(OUT, exist_ok=True)
    fog_corridor()
    glass()
