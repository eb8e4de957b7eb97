#!/usr/bin/python3
"""Writes glTF loader test cases into examples/scenes/ and checks them by reading them back:

  morph.gltf              a cube (-0.5..0.5) with two morph targets and mesh weights [0.5, 0.25]
  morph-node-weights.gltf the same, but the node has weights [1.0, 0.0] (they override the mesh's)
  duck-quantized.gltf     examples/models/Duck with KHR_mesh_quantization: POSITION as SHORT
      (+ .bin)            normalized, NORMAL as BYTE normalized, TEXCOORD_0 as UNSIGNED_SHORT
                          normalized; a node "dequantize" (uniform scale = half extent, translation
                          = centre) is inserted between the Duck's node chain and the mesh
  duck-dequantized.gltf   the float reference for the same quantised data: same nodes, material
      (+ .bin)            and indices, attributes as FLOAT holding exactly the float32 values a
                          loader gets by dequantising (float(q) / 32767.0f etc.), so renders of the
                          two files should be bit-identical
  duck-quantized.png      the Duck's texture (copied from the GLB), used by both Duck files

Expected morphed bounds (they are also in each morph file's top-level extras.expected_bounds):
  morph.gltf              min [-0.5, -0.5, -0.5], max [1.0, 1.0, 0.5]
      (x: 0.5 + 0.5 * 1.0; y: 0.5 + 0.25 * 2.0)
  morph-node-weights.gltf min [-0.5, -0.5, -0.5], max [1.5, 0.5, 0.5]
      (x: 0.5 + 1.0 * 1.0; target 1 has weight 0)
Target 1's NORMAL displacements are zero except at vertex 8 (the first vertex of the +y face,
position (-0.5, 0.5, -0.5), normal (0, 1, 0)), whose displacement is (0.25, 0, 0). Its morphed,
not renormalised normal is (0.0625, 1, 0) in morph.gltf and (0, 1, 0) in morph-node-weights.gltf
(extras.expected_normal).

The Duck files derive from the Duck sample model (SCEA Shared Source License 1.0, see
examples/models/Duck/); their asset.copyright says so.

Run: /usr/bin/python3 scripts/make_gltf_cases.py          (writes, then checks)
     /usr/bin/python3 scripts/make_gltf_cases.py --check  (checks the existing files only)
"""
import base64
import json
import os
import struct
import sys

import numpy as np

sys.dont_write_bytecode = True  # make_scenes is imported: leave no __pycache__ in scripts/

from make_scenes import OUT, Builder, cube

DUCK_GLB = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples", "models", "Duck", "glTF-Binary", "Duck.glb")
DUCK_COPYRIGHT = ("Duck: Copyright 2006 Sony Computer Entertainment Inc. Licensed under the SCEA Shared Source "
                  "License, Version 1.0 (examples/models/Duck/LICENSE-SCEA-1.0.txt). Quantised by shade "
                  "scripts/make_gltf_cases.py")
GENERATOR = "shade scripts/make_gltf_cases.py"
IMAGE = "duck-quantized.png"

BYTE, UNSIGNED_BYTE, SHORT, UNSIGNED_SHORT, UNSIGNED_INT, FLOAT = 5120, 5121, 5122, 5123, 5125, 5126
NUMPY_TYPE = {BYTE: "<i1", UNSIGNED_BYTE: "<u1", SHORT: "<i2", UNSIGNED_SHORT: "<u2", UNSIGNED_INT: "<u4", FLOAT: "<f4"}
COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963


# ---------------------------------------------------------------------------------------------
# Morph targets

MESH_WEIGHTS = [0.5, 0.25]
NODE_WEIGHTS = [1.0, 0.0]
NORMAL_VERTEX = 8                      # the first vertex of the +y face in make_scenes.cube()
NORMAL_DELTA = [0.25, 0.0, 0.0]        # target 1's only non-zero NORMAL displacement


def morph_targets(pos):
    """Target 0: +1.0 in x for every vertex with x > 0; target 1: +2.0 in y for every vertex with
    y > 0, and a NORMAL displacement of NORMAL_DELTA at NORMAL_VERTEX (zero elsewhere)."""
    t0, t1, n1 = [], [], []
    for v in range(len(pos) // 3):
        x, y, _ = pos[3 * v:3 * v + 3]
        t0 += [1.0 if x > 0 else 0.0, 0.0, 0.0]
        t1 += [0.0, 2.0 if y > 0 else 0.0, 0.0]
        n1 += NORMAL_DELTA if v == NORMAL_VERTEX else [0.0, 0.0, 0.0]
    return t0, t1, n1


def morph(name, node_weights):
    b = Builder()
    b.g["asset"]["generator"] = GENERATOR
    pos, nor, idx = cube()
    mat = b.material("Morphed", [0.8, 0.6, 0.3, 1.0], roughness=0.6)
    mesh = b.mesh("morph-cube", pos, nor, idx, mat)
    t0, t1, n1 = morph_targets(pos)
    # Builder._accessor writes min/max for every VEC3 accessor (required for target POSITION).
    targets = [{"POSITION": b._accessor(t0, "VEC3", FLOAT)},
               {"POSITION": b._accessor(t1, "VEC3", FLOAT), "NORMAL": b._accessor(n1, "VEC3", FLOAT)}]
    b.g["meshes"][mesh]["primitives"][0]["targets"] = targets
    b.g["meshes"][mesh]["weights"] = MESH_WEIGHTS
    b.g["meshes"][mesh]["extras"] = {"targetNames": ["x-positive+1", "y-positive+2"]}
    b.node("morph-cube", mesh)
    if node_weights is not None:
        b.g["nodes"][-1]["weights"] = node_weights
    w = node_weights if node_weights is not None else MESH_WEIGHTS
    b.g["extras"] = {"expected_bounds": {"min": [-0.5, -0.5, -0.5], "max": [0.5 + w[0] * 1.0, 0.5 + w[1] * 2.0, 0.5]},
                     "expected_normal": {"vertex": NORMAL_VERTEX, "normal_unnormalized": [w[1] * NORMAL_DELTA[0], 1.0, 0.0]}}
    b.write(name)


# ---------------------------------------------------------------------------------------------
# Reading glTF / GLB

def read_glb(path):
    """(json, bin bytes) of a GLB: 12-byte header, then a JSON chunk and an optional BIN chunk."""
    data = open(path, "rb").read()
    magic, version, length = struct.unpack_from("<III", data, 0)
    assert magic == 0x46546C67 and version == 2 and length == len(data), path
    offset, doc, blob = 12, None, None
    while offset < length:
        chunk_length, chunk_type = struct.unpack_from("<II", data, offset)
        chunk = data[offset + 8:offset + 8 + chunk_length]
        if chunk_type == 0x4E4F534A:
            doc = json.loads(chunk.decode("utf-8"))
        elif chunk_type == 0x004E4942 and blob is None:
            blob = bytes(chunk)
        offset += 8 + chunk_length
    return doc, [blob]


def read_gltf(path):
    """(json, [buffer bytes]) of a .gltf with data: URIs or side files."""
    doc = json.load(open(path))
    buffers = []
    for b in doc["buffers"]:
        uri = b["uri"]
        if uri.startswith("data:"):
            blob = base64.b64decode(uri.split(",", 1)[1])
        else:
            blob = open(os.path.join(os.path.dirname(path), uri), "rb").read()
        assert len(blob) >= b["byteLength"], path
        buffers.append(blob)
    return doc, buffers


def accessor(doc, buffers, index):
    """The raw values (stored component type, no normalisation) of a non-sparse accessor, shape
    (count, components)."""
    acc = doc["accessors"][index]
    view = doc["bufferViews"][acc["bufferView"]]
    dtype = np.dtype(NUMPY_TYPE[acc["componentType"]])
    n = COMPONENTS[acc["type"]]
    stride = view.get("byteStride", dtype.itemsize * n)
    start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    assert start % dtype.itemsize == 0 and stride % dtype.itemsize == 0
    assert acc.get("byteOffset", 0) + stride * (acc["count"] - 1) + dtype.itemsize * n <= view["byteLength"]
    blob = buffers[view["buffer"]]
    raw = np.frombuffer(blob, dtype, count=(stride // dtype.itemsize) * (acc["count"] - 1) + n, offset=start)
    return raw.reshape(-1)[:0] if acc["count"] == 0 else np.lib.stride_tricks.as_strided(
        raw, shape=(acc["count"], n), strides=(stride, dtype.itemsize)).copy()


def dequantize(values, component_type, normalized):
    """float32 values exactly as a loader computes them: float(q) / 32767.0f (max with -1) etc.,
    a correctly rounded float32 division."""
    if component_type == FLOAT:
        return values.astype(np.float32)
    q = values.astype(np.float32)
    if not normalized:
        return q
    if component_type == BYTE:
        return np.maximum(q / np.float32(127), np.float32(-1))
    if component_type == UNSIGNED_BYTE:
        return q / np.float32(255)
    if component_type == SHORT:
        return np.maximum(q / np.float32(32767), np.float32(-1))
    if component_type == UNSIGNED_SHORT:
        return q / np.float32(65535)
    raise ValueError(component_type)


def attribute(doc, buffers, index):
    acc = doc["accessors"][index]
    return dequantize(accessor(doc, buffers, index), acc["componentType"], acc.get("normalized", False))


# ---------------------------------------------------------------------------------------------
# Quantised Duck

def f32(x):
    """x rounded to float32, as a Python float (JSON writes it so that it reads back exactly)."""
    return float(np.float32(x))


class BinWriter:
    """A side .bin buffer with 4-byte aligned bufferViews."""

    def __init__(self, doc):
        self.doc, self.data = doc, bytearray()
        doc["bufferViews"] = []

    def view(self, blob, target=None, stride=None):
        while len(self.data) % 4:
            self.data.append(0)
        v = {"buffer": 0, "byteOffset": len(self.data), "byteLength": len(blob)}
        if stride:
            v["byteStride"] = stride
        if target:
            v["target"] = target
        self.doc["bufferViews"].append(v)
        self.data += blob
        return len(self.doc["bufferViews"]) - 1

    def vertex_view(self, values, dtype):
        """values (count, n) as `dtype`, each element padded to a multiple of 4 bytes (glTF requires
        vertex attribute elements to be 4-byte aligned)."""
        values = np.ascontiguousarray(values, dtype=np.dtype(dtype))
        size = values.shape[1] * values.dtype.itemsize
        stride = (size + 3) // 4 * 4
        rows = np.zeros((values.shape[0], stride), np.uint8)
        rows[:, :size] = values.view(np.uint8).reshape(values.shape[0], size)
        return self.view(rows.tobytes(), ARRAY_BUFFER, stride if stride != size else None)

    def write(self, path):
        with open(path, "wb") as f:
            f.write(bytes(self.data))
        self.doc["buffers"] = [{"byteLength": len(self.data), "uri": os.path.basename(path)}]


def quantize_duck():
    """Returns the two documents' data: (quantised attributes, dequantised float32 attributes,
    index bytes, image bytes, original doc, centre, half extent)."""
    doc, buffers = read_glb(DUCK_GLB)
    assert len(doc["meshes"]) == 1 and len(doc["meshes"][0]["primitives"]) == 1
    prim = doc["meshes"][0]["primitives"][0]
    pos = attribute(doc, buffers, prim["attributes"]["POSITION"]).astype(np.float64)
    nor = attribute(doc, buffers, prim["attributes"]["NORMAL"]).astype(np.float64)
    uv = attribute(doc, buffers, prim["attributes"]["TEXCOORD_0"]).astype(np.float64)

    # One uniform half extent so that the dequantisation node has a uniform scale. Centre and half
    # extent are float32 values (the node's TRS is read as float); the half extent is nudged up
    # until every |p - centre| / half_extent <= 1.
    lo, hi = pos.min(axis=0), pos.max(axis=0)
    centre = np.array([f32(c) for c in (lo + hi) / 2])
    half = np.float32((hi - lo).max() / 2)
    while np.abs(pos - centre).max() / float(half) > 1.0:
        half = np.nextafter(half, np.float32(np.inf))
    half = float(half)
    q_pos = np.clip(np.round(32767.0 * (pos - centre) / half), -32767, 32767).astype(np.int16)

    if np.abs(nor).max() > 1.0:
        print("warning: normal components outside [-1, 1], clamped")
    q_nor = np.clip(np.round(127.0 * nor), -127, 127).astype(np.int8)

    outside = int(((uv < 0) | (uv > 1)).any(axis=1).sum())
    print("Duck TEXCOORD_0 in [%.6f, %.6f] x [%.6f, %.6f]; %d of %d outside [0, 1] (clamped)"
          % (uv[:, 0].min(), uv[:, 0].max(), uv[:, 1].min(), uv[:, 1].max(), outside, len(uv)))
    q_uv = np.round(65535.0 * np.clip(uv, 0.0, 1.0)).astype(np.uint16)

    quantized = {"POSITION": (q_pos, SHORT), "NORMAL": (q_nor, BYTE), "TEXCOORD_0": (q_uv, UNSIGNED_SHORT)}
    dequantized = {k: dequantize(v, t, True) for k, (v, t) in quantized.items()}

    idx_acc = doc["accessors"][prim["indices"]]
    indices = accessor(doc, buffers, prim["indices"])
    image = doc["images"][0]
    iv = doc["bufferViews"][image["bufferView"]]
    png = buffers[0][iv.get("byteOffset", 0):iv.get("byteOffset", 0) + iv["byteLength"]]
    assert image.get("mimeType") == "image/png" and png[:8] == b"\x89PNG\r\n\x1a\n"
    return quantized, dequantized, (indices, idx_acc["componentType"]), png, doc, centre, half


def duck_document(src, centre, half, quantized_flag):
    """The Duck's nodes, camera, material, texture and sampler, with a "dequantize" node (appended,
    so the original node indices are kept) between the mesh's node and the mesh."""
    g = {"asset": {"version": "2.0", "generator": GENERATOR, "copyright": DUCK_COPYRIGHT}}
    if quantized_flag:
        g["extensionsUsed"] = ["KHR_mesh_quantization"]
        g["extensionsRequired"] = ["KHR_mesh_quantization"]
    g["scene"] = src.get("scene", 0)
    g["scenes"] = json.loads(json.dumps(src["scenes"]))
    nodes = json.loads(json.dumps(src["nodes"]))
    holders = [i for i, n in enumerate(nodes) if "mesh" in n]
    assert len(holders) == 1
    holder = nodes[holders[0]]
    holder.setdefault("name", "LOD3sp")
    deq = {"name": "dequantize", "translation": [float(c) for c in centre], "scale": [half, half, half],
           "mesh": holder.pop("mesh")}
    holder["children"] = holder.get("children", []) + [len(nodes)]
    nodes.append(deq)
    g["nodes"] = nodes
    for key in ("cameras", "materials", "textures", "samplers"):
        if key in src:
            g[key] = json.loads(json.dumps(src[key]))
    g["images"] = [{"uri": IMAGE}]
    g["meshes"] = json.loads(json.dumps(src["meshes"]))
    g["accessors"] = []
    g["extras"] = {"dequantization": {"node": len(nodes) - 1, "center": deq["translation"], "half_extent": half,
                                      "note": "POSITION = translation + scale * max(q / 32767, -1)"}}
    return g


def write_duck(name, src, centre, half, attributes, indices, quantized_flag):
    g = duck_document(src, centre, half, quantized_flag)
    w = BinWriter(g)
    prim = g["meshes"][0]["primitives"][0]
    new_attrs = {}
    for key in ("POSITION", "NORMAL", "TEXCOORD_0"):
        values, ctype = attributes[key]
        view = w.vertex_view(values, NUMPY_TYPE[ctype])
        acc = {"bufferView": view, "componentType": ctype, "count": len(values),
               "type": {2: "VEC2", 3: "VEC3"}[values.shape[1]]}
        if ctype != FLOAT:
            acc["normalized"] = True
            acc["min"] = [int(v) for v in values.min(axis=0)]
            acc["max"] = [int(v) for v in values.max(axis=0)]
        else:
            acc["min"] = [float(v) for v in values.min(axis=0)]
            acc["max"] = [float(v) for v in values.max(axis=0)]
        g["accessors"].append(acc)
        new_attrs[key] = len(g["accessors"]) - 1
    prim["attributes"] = new_attrs
    idx, ictype = indices
    view = w.view(np.ascontiguousarray(idx.reshape(-1), NUMPY_TYPE[ictype]).tobytes(), ELEMENT_ARRAY_BUFFER)
    g["accessors"].append({"bufferView": view, "componentType": ictype, "count": int(idx.size), "type": "SCALAR",
                           "min": [int(idx.min())], "max": [int(idx.max())]})
    prim["indices"] = len(g["accessors"]) - 1
    w.write(os.path.join(OUT, name.replace(".gltf", ".bin")))
    with open(os.path.join(OUT, name), "w") as f:
        json.dump(g, f, indent=1)
    print("wrote", os.path.relpath(os.path.join(OUT, name)), "+", g["buffers"][0]["uri"])


def duck():
    quantized, dequantized, indices, png, src, centre, half = quantize_duck()
    with open(os.path.join(OUT, IMAGE), "wb") as f:
        f.write(png)
    print("wrote", os.path.relpath(os.path.join(OUT, IMAGE)))
    write_duck("duck-quantized.gltf", src, centre, half, quantized, indices, True)
    write_duck("duck-dequantized.gltf", src, centre, half, {k: (v, FLOAT) for k, v in dequantized.items()}, indices, False)


# ---------------------------------------------------------------------------------------------
# Self-check

def check_morph(name, expect_weights):
    doc, buffers = read_gltf(os.path.join(OUT, name))
    mesh = doc["meshes"][0]
    prim = mesh["primitives"][0]
    node = doc["nodes"][0]
    weights = node.get("weights", mesh.get("weights"))
    assert weights == expect_weights, (name, weights)
    for t in prim["targets"]:
        for key, index in t.items():
            acc = doc["accessors"][index]
            values = attribute(doc, buffers, index)
            assert acc["min"] == values.min(axis=0).tolist() and acc["max"] == values.max(axis=0).tolist(), (name, key)
    pos = attribute(doc, buffers, prim["attributes"]["POSITION"]).astype(np.float64)
    nor = attribute(doc, buffers, prim["attributes"]["NORMAL"]).astype(np.float64)
    for w, t in zip(weights, prim["targets"]):
        pos = pos + w * attribute(doc, buffers, t["POSITION"])
        if "NORMAL" in t:
            nor = nor + w * attribute(doc, buffers, t["NORMAL"])
    bounds = doc["extras"]["expected_bounds"]
    assert pos.min(axis=0).tolist() == bounds["min"] and pos.max(axis=0).tolist() == bounds["max"], (name, pos.min(0), pos.max(0))
    en = doc["extras"]["expected_normal"]
    assert nor[en["vertex"]].tolist() == en["normal_unnormalized"], (name, nor[en["vertex"]])
    print("check %s: weights %s, morphed bounds %s .. %s, normal[%d] %s" % (
        name, weights, bounds["min"], bounds["max"], en["vertex"], en["normal_unnormalized"]))


def check_duck():
    src, sbuf = read_glb(DUCK_GLB)
    qdoc, qbuf = read_gltf(os.path.join(OUT, "duck-quantized.gltf"))
    fdoc, fbuf = read_gltf(os.path.join(OUT, "duck-dequantized.gltf"))
    assert qdoc["extensionsRequired"] == ["KHR_mesh_quantization"] == qdoc["extensionsUsed"]
    assert "extensionsUsed" not in fdoc and "extensionsRequired" not in fdoc
    for key in ("scenes", "nodes", "cameras", "materials", "textures", "samplers", "images", "meshes"):
        if key == "meshes":
            strip = lambda d: [{"primitives": [{k: v for k, v in p.items() if k not in ("attributes", "indices")}
                                               for p in m["primitives"]]} for m in d["meshes"]]
            assert strip(qdoc) == strip(fdoc)
        else:
            assert qdoc[key] == fdoc[key], key
    assert qdoc["images"] == [{"uri": IMAGE}]
    png = open(os.path.join(OUT, IMAGE), "rb").read()
    iv = src["bufferViews"][src["images"][0]["bufferView"]]
    assert png == sbuf[0][iv.get("byteOffset", 0):iv.get("byteOffset", 0) + iv["byteLength"]]
    # The original node chain is kept; the dequantisation node, appended, is the only new one and
    # is the only child added to the node that held the mesh.
    assert len(qdoc["nodes"]) == len(src["nodes"]) + 1
    for old, new in zip(src["nodes"], qdoc["nodes"]):
        if "mesh" in old:
            assert "mesh" not in new and new["children"] == old.get("children", []) + [len(src["nodes"])]
            old = dict(old, children=new["children"], name=new["name"])
            del old["mesh"]
        assert old == new, (old, new)
    dq = qdoc["nodes"][-1]
    assert dq["mesh"] == 0 and set(dq) == {"name", "translation", "scale", "mesh"}
    half, centre = dq["scale"][0], np.array(dq["translation"])
    assert dq["scale"] == [half] * 3 and f32(half) == half and all(f32(c) == c for c in centre)

    sp = src["meshes"][0]["primitives"][0]
    qp = qdoc["meshes"][0]["primitives"][0]
    fp = fdoc["meshes"][0]["primitives"][0]
    expect = {"POSITION": SHORT, "NORMAL": BYTE, "TEXCOORD_0": UNSIGNED_SHORT}
    for key, ctype in expect.items():
        qa, fa = qdoc["accessors"][qp["attributes"][key]], fdoc["accessors"][fp["attributes"][key]]
        assert qa["componentType"] == ctype and qa["normalized"] is True and fa["componentType"] == FLOAT
        raw = accessor(qdoc, qbuf, qp["attributes"][key])
        assert qa["min"] == raw.min(axis=0).tolist() and qa["max"] == raw.max(axis=0).tolist(), key
        assert all(isinstance(v, int) for v in qa["min"] + qa["max"])
        view = qdoc["bufferViews"][qa["bufferView"]]
        assert view.get("byteStride", raw.dtype.itemsize * raw.shape[1]) % 4 == 0 and view["byteOffset"] % 4 == 0
        deq = attribute(qdoc, qbuf, qp["attributes"][key])
        ref = attribute(fdoc, fbuf, fp["attributes"][key])
        assert deq.dtype == ref.dtype == np.float32
        assert np.array_equal(deq.view(np.uint32), ref.view(np.uint32)), key + ": not bit-identical"
        assert fa["min"] == ref.min(axis=0).tolist() and fa["max"] == ref.max(axis=0).tolist(), key
        orig = attribute(src, sbuf, sp["attributes"][key]).astype(np.float64)
        if key == "POSITION":
            world = centre + half * ref.astype(np.float64)   # in the frame of the Duck's mesh node
            err = np.abs(world - orig).max(axis=0)
            bound = half / 32767 + 4 * np.finfo(np.float32).eps * (np.abs(centre) + half)
            assert (err <= bound).all(), (err, bound)
            print("check POSITION: SHORT normalized, centre %s, half extent %r; max |dequantised - original| per axis "
                  "%s = %.4f x half_extent/32767 (%.6g; checked: <= 1 x + float eps)" % (
                      centre.tolist(), half, ["%.6g" % e for e in err], err.max() / (half / 32767), half / 32767))
        else:
            scale = 127 if key == "NORMAL" else 65535
            err = np.abs(ref.astype(np.float64) - np.clip(orig, -1.0, 1.0)).max(axis=0)
            assert (err <= 0.5 / scale + 1e-6).all(), (key, err)
            print("check %s: %s normalized, max error per component %s (bound 0.5/%d = %.3g)" % (
                key, {BYTE: "BYTE", UNSIGNED_SHORT: "UNSIGNED_SHORT"}[ctype], ["%.3g" % e for e in err], scale, 0.5 / scale))
    for doc, buf, prim in ((qdoc, qbuf, qp), (fdoc, fbuf, fp)):
        assert np.array_equal(accessor(doc, buf, prim["indices"]), accessor(src, sbuf, sp["indices"]))
        assert doc["accessors"][prim["indices"]]["componentType"] == src["accessors"][sp["indices"]]["componentType"]
    print("check duck: indices (%d, %d triangles), nodes, material, texture and image as in Duck.glb; "
          "quantised and float attributes bit-identical after dequantisation" % (
              src["accessors"][sp["indices"]]["count"], src["accessors"][sp["indices"]]["count"] // 3))


def check():
    check_morph("morph.gltf", MESH_WEIGHTS)
    check_morph("morph-node-weights.gltf", NODE_WEIGHTS)
    check_duck()
    for name in ("morph.gltf", "morph-node-weights.gltf", "duck-quantized.gltf", "duck-quantized.bin",
                 "duck-dequantized.gltf", "duck-dequantized.bin", IMAGE):
        print("%8d  %s" % (os.path.getsize(os.path.join(OUT, name)), os.path.relpath(os.path.join(OUT, name))))


if __name__ == "__main__":
    if sys.argv[1:] not in ([], ["--check"]):
        sys.exit("usage: make_gltf_cases.py [--check]")
    if not sys.argv[1:]:
        os.makedirs(OUT, exist_ok=True)
        morph("morph.gltf", None)
        morph("morph-node-weights.gltf", NODE_WEIGHTS)
        duck()
    check()
