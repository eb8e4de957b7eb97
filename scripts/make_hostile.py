#!/usr/bin/python3
"""Writes the hostile-input corpus in tests/hostile/: malformed glTF files and
configs, each of which shade must answer with one clear error line, exit code 2,
no crash and no output file (tests/cli/hostile_test.cpp runs them); and, in
tests/fuzz/seeds/, small valid .glb files that reach the paths the samples reach
only in large files (an image in a bufferView, interleaved strides, sparse data),
so that fuzz_gltf starts next to them (scripts/fuzz.sh seeds from both folders).
Run: /usr/bin/python3 scripts/make_hostile.py
"""
import base64
import copy
import json
import os
import struct
import zlib

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
OUT = os.path.join(ROOT, "tests", "hostile")


def data_uri(blob):
    return "data:application/octet-stream;base64," + base64.b64encode(blob).decode()


def quad():
    pos = struct.pack("<12f", 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0)
    idx = struct.pack("<6H", 0, 1, 2, 0, 2, 3)
    blob = pos + idx
    return {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
            "meshes": [{"name": "quad", "primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
            "buffers": [{"byteLength": len(blob), "uri": data_uri(blob)}],
            "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 12}],
            "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                          {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}]}


def write_json(name, g):
    with open(os.path.join(OUT, name), "w") as f:
        json.dump(g, f, indent=1)


def variant(name, change):
    g = copy.deepcopy(quad())
    change(g)
    write_json(name, g)


def undecodable_texture(g):
    """A base-colour texture whose image is not an image: an error, since a slot the render reads needs it."""
    g["meshes"][0]["primitives"][0]["material"] = 0
    g["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
    g["textures"] = [{"source": 0}]
    g["images"] = [{"uri": "data:image/png;base64," + base64.b64encode(b"not a png at all").decode()}]


def sparse_count(g):
    """A sparse accessor whose count does not fit tinygltf's int: refused by the field's path, not dropped."""
    g["accessors"][0]["sparse"] = {"count": 2 ** 31, "indices": {"bufferView": 1, "componentType": 5123},
                                   "values": {"bufferView": 0}}


def huge_png(width, height):
    """A valid 1-bit greyscale PNG of width x height, all black: small on disk, gigabytes decoded."""
    row = b"\0" + bytes((width + 7) // 8)
    compressor = zlib.compressobj(9)
    data = b"".join(compressor.compress(row) for _ in range(height)) + compressor.flush()

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 1, 0, 0, 0, 0)) +
            chunk(b"IDAT", data) + chunk(b"IEND", b""))


def huge_texture(g):
    """A 30000x30000 base-colour texture: refused as too large, not as an unknown format."""
    undecodable_texture(g)
    g["images"] = [{"uri": "huge-texture.png"}]


def glb(doc, binary):
    """A .glb of a JSON document and one BIN chunk, each padded to 4 bytes as the spec says."""
    text = json.dumps(doc, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    binary += b"\0" * (-len(binary) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(binary), 0x004E4942) + binary
    return b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body


def image_in_view(offset, length, blob=b"\x89PNG\r\n\x1a\n" + bytes(28), textured=False):
    """A .glb whose only image lies in a bufferView of (offset, length) over a buffer of `blob`:
    a view past its buffer once made tinygltf hand the heap beyond it to the image decoder."""
    doc = {"asset": {"version": "2.0"}, "buffers": [{"byteLength": len(blob)}],
           "bufferViews": [{"buffer": 0, "byteOffset": offset, "byteLength": length}],
           "images": [{"bufferView": 0, "mimeType": "image/png"}]}
    if textured:  # a triangle that samples it, so an image that slipped through would become texels
        pos = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
        doc["buffers"].append({"byteLength": len(pos), "uri": data_uri(pos)})
        doc["bufferViews"].append({"buffer": 1, "byteLength": len(pos)})
        doc.update(textures=[{"source": 0}], materials=[{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
                   accessors=[{"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3",
                               "min": [0, 0, 0], "max": [1, 1, 0]}],
                   meshes=[{"primitives": [{"attributes": {"POSITION": 0}, "material": 0}]}],
                   nodes=[{"mesh": 0}], scenes=[{"nodes": [0]}])
    return glb(doc, blob)


def tiny_png():
    """A valid 2x2 RGB PNG."""
    rows = b"".join(b"\0" + bytes([255, 0, 0, 0, 255, 0]) for _ in range(2))

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 2, 2, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


def textured_triangle(interleaved=False, sparse=False):
    """A valid .glb: a triangle with normals and uvs (interleaved in one strided view, or one
    view each), a base-colour PNG in a bufferView, and optionally sparse positions."""
    pos = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
    nrm = [(0, 0, 1)] * 3
    uv = [(0, 0), (1, 0), (0, 1)]
    if interleaved:
        vertices = b"".join(struct.pack("<8f", *p, *n, *t) for p, n, t in zip(pos, nrm, uv))
        views = [{"buffer": 0, "byteOffset": 0, "byteLength": len(vertices), "byteStride": 32, "target": 34962}]
        accessors = [{"bufferView": 0, "byteOffset": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                      "min": [0, 0, 0], "max": [1, 1, 0]},
                     {"bufferView": 0, "byteOffset": 12, "componentType": 5126, "count": 3, "type": "VEC3"},
                     {"bufferView": 0, "byteOffset": 24, "componentType": 5126, "count": 3, "type": "VEC2"}]
        blob = vertices
    else:
        parts = [b"".join(struct.pack("<3f", *p) for p in pos), b"".join(struct.pack("<3f", *n) for n in nrm),
                 b"".join(struct.pack("<2f", *t) for t in uv)]
        views, blob = [], b""
        for part in parts:
            views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(part)})
            blob += part
        accessors = [{"bufferView": i, "componentType": 5126, "count": 3, "type": t}
                     for i, t in enumerate(["VEC3", "VEC3", "VEC2"])]
        accessors[0].update(min=[0, 0, 0], max=[1, 1, 0])
    if sparse:
        extra = struct.pack("<H", 2) + b"\0\0" + struct.pack("<3f", 0, 2, 0)
        views += [{"buffer": 0, "byteOffset": len(blob), "byteLength": 2},
                  {"buffer": 0, "byteOffset": len(blob) + 4, "byteLength": 12}]
        blob += extra
        accessors[0]["sparse"] = {"count": 1, "indices": {"bufferView": len(views) - 2, "componentType": 5123},
                                  "values": {"bufferView": len(views) - 1}}
        accessors[0]["max"] = [1, 2, 0]
    png = tiny_png()
    views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(png)})
    blob += png
    doc = {"asset": {"version": "2.0"}, "buffers": [{"byteLength": len(blob)}], "bufferViews": views,
           "accessors": accessors, "images": [{"bufferView": len(views) - 1, "mimeType": "image/png"}],
           "samplers": [{"magFilter": 9728, "wrapS": 33071}], "textures": [{"source": 0, "sampler": 0}],
           "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "material": 0}]}],
           "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0}
    return glb(doc, blob)


def write_fuzz_seeds():
    seeds = os.path.join(ROOT, "tests", "fuzz", "seeds")
    os.makedirs(seeds, exist_ok=True)
    for name, blob in [("image-in-view.glb", textured_triangle()),
                       ("interleaved-stride.glb", textured_triangle(interleaved=True)),
                       ("sparse-positions.glb", textured_triangle(sparse=True))]:
        open(os.path.join(seeds, name), "wb").write(blob)
    print("wrote", len(os.listdir(seeds)), "files to", os.path.relpath(seeds))


def main():
    os.makedirs(OUT, exist_ok=True)
    box = open(os.path.join(ROOT, "examples", "models", "Box", "glTF-Binary", "Box.glb"), "rb").read()
    open(os.path.join(OUT, "truncated.glb"), "wb").write(box[:100])
    open(os.path.join(OUT, "wrong-magic.glb"), "wb").write(b"glTX" + box[4:])
    open(os.path.join(OUT, "image-view-past-buffer.glb"), "wb").write(image_in_view(0, 2 ** 31 - 1))
    open(os.path.join(OUT, "image-view-offset-past-buffer.glb"), "wb").write(image_in_view(4096, 16))
    open(os.path.join(OUT, "image-view-a-little-past.glb"), "wb").write(image_in_view(0, 36 + 400, textured=True))
    open(os.path.join(OUT, "bad-json.gltf"), "w").write('{"asset": {"version": "2.0"}, "nodes": [ {"mesh": 0 ]}')
    variant("accessor-offset-out-of-range.gltf", lambda g: g["accessors"][0].update(byteOffset=4000))
    variant("index-out-of-range.gltf", lambda g: g["buffers"][0].update(
        uri=data_uri(struct.pack("<12f", 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0) + struct.pack("<6H", 0, 1, 2, 0, 2, 999))))
    variant("buffer-length-lies.gltf", lambda g: g["bufferViews"][0].update(byteLength=4800))
    variant("huge-count.gltf", lambda g: g["accessors"][0].update(count=4000000000))
    variant("huge-count-without-data.gltf", lambda g: g["accessors"][0].update(count=4000000000, bufferView=None) or g["accessors"][0].pop("bufferView"))
    variant("missing-external-file.gltf", lambda g: g["buffers"][0].update(uri="missing.bin"))
    variant("uri-escapes-folder.gltf", lambda g: g["buffers"][0].update(uri="../../../../../../etc/passwd", byteLength=60))
    variant("uri-is-a-folder.gltf", lambda g: g["buffers"][0].update(uri="."))
    variant("malformed-data-uri.gltf", lambda g: g["buffers"][0].update(uri="data:application/octet-stream;base64,@@@@not-base64"))
    variant("cyclic-nodes.gltf", lambda g: g.update(nodes=[{"children": [1]}, {"children": [0], "mesh": 0}]))
    variant("bad-buffer-view.gltf", lambda g: g["accessors"][0].update(bufferView=7))
    variant("no-position.gltf", lambda g: g["meshes"][0]["primitives"][0].update(attributes={}))
    variant("undecodable-texture.gltf", undecodable_texture)
    variant("negative-index.gltf", lambda g: g["meshes"][0]["primitives"][0].update(indices=-5))
    variant("sparse-count.gltf", sparse_count)
    open(os.path.join(OUT, "huge-texture.png"), "wb").write(huge_png(30000, 30000))
    variant("huge-texture.gltf", huge_texture)
    variant("bad-material.gltf", lambda g: g["meshes"][0]["primitives"][0].update(material=5))
    open(os.path.join(OUT, "wrong-yaml-types.yaml"), "w").write("image: {width: [960]}\nlights: many\n")
    open(os.path.join(OUT, "not-a-mapping.yaml"), "w").write("- just\n- a list\n")
    open(os.path.join(OUT, "binary-garbage.yaml"), "wb").write(bytes(range(256)))
    open(os.path.join(OUT, "deep-nesting.yaml"), "w").write("image: " + "[" * 5000 + "]" * 5000 + "\n")
    open(os.path.join(OUT, "deep-nesting.json"), "w").write('{"image": ' + "[" * 5000 + "]" * 5000 + "}")
    print("wrote", len(os.listdir(OUT)), "files to", os.path.relpath(OUT))
    write_fuzz_seeds()


main()
