#!/usr/bin/env python3
"""Writes the loader's test scenes: tests/data/good/ (tiny valid models, values checked by
tests/test_scene.cpp) and tests/data/bad/ (one broken file per failure case, checked by
tests/test_scene_bad.cpp and tests/test_bake_bad_input.cpp). Deterministic; re-run after a
change:  python3 tests/data/make_scene_data.py
"""
import base64
import copy
import json
import math
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
GOOD = os.path.join(HERE, "good")
BAD = os.path.join(HERE, "bad")

FLOAT, UBYTE, USHORT, UINT = 5126, 5121, 5123, 5125
BYTE, SHORT = 5120, 5122


def png(width, height, pixels, channels):
    """Minimal 8-bit PNG; pixels: rows of flat channel values."""
    def chunk(tag, data):
        c = struct.pack(">I", len(data)) + tag + data
        return c + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)
    color_type = {1: 0, 2: 4, 3: 2, 4: 6}[channels]
    raw = b"".join(b"\x00" + bytes(row) for row in pixels)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8,
                                                              color_type, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


class Gltf:
    def __init__(self):
        self.j = {"asset": {"version": "2.0", "generator": "make_scene_data.py"}}
        self.bin = bytearray()

    def _list(self, key):
        return self.j.setdefault(key, [])

    def view(self, data, stride=None):
        while len(self.bin) % 4:
            self.bin += b"\x00"
        v = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if stride:
            v["byteStride"] = stride
        self.bin += data
        self._list("bufferViews").append(v)
        return len(self.j["bufferViews"]) - 1

    def accessor(self, data, ctype, count, typ, normalized=False, minmax=None):
        a = {"bufferView": self.view(data), "componentType": ctype, "count": count, "type": typ}
        if normalized:
            a["normalized"] = True
        if minmax:
            a["min"], a["max"] = minmax
        self._list("accessors").append(a)
        return len(self.j["accessors"]) - 1

    def vec3(self, pts):
        flat = [c for p in pts for c in p]
        mm = ([min(p[i] for p in pts) for i in range(3)], [max(p[i] for p in pts) for i in range(3)])
        return self.accessor(struct.pack("<%df" % len(flat), *flat), FLOAT, len(pts), "VEC3",
                             minmax=mm)

    def vec2(self, pts):
        flat = [c for p in pts for c in p]
        return self.accessor(struct.pack("<%df" % len(flat), *flat), FLOAT, len(pts), "VEC2")

    def indices(self, idx, ctype=USHORT):
        fmt = {UBYTE: "B", USHORT: "H", UINT: "I"}[ctype]
        return self.accessor(struct.pack("<%d%s" % (len(idx), fmt), *idx), ctype, len(idx),
                             "SCALAR")

    def mesh(self, prims):
        self._list("meshes").append({"primitives": prims})
        return len(self.j["meshes"]) - 1

    def node(self, **kw):
        self._list("nodes").append(kw)
        return len(self.j["nodes"]) - 1

    def scene(self, roots):
        self.j["scenes"] = [{"nodes": roots}]
        self.j["scene"] = 0

    def json_with_buffer(self, uri=None):
        j = copy.deepcopy(self.j)
        if self.bin or "bufferViews" in j:
            data = bytes(self.bin)
            j["buffers"] = [{"byteLength": len(data), "uri": uri if uri else
                             "data:application/octet-stream;base64," +
                             base64.b64encode(data).decode()}]
        return j

    def glb(self):
        j = copy.deepcopy(self.j)
        data = bytes(self.bin)
        while len(data) % 4:
            data += b"\x00"
        j["buffers"] = [{"byteLength": len(self.bin)}]
        js = json.dumps(j, separators=(",", ":")).encode()
        while len(js) % 4:
            js += b" "
        body = struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(data),
                                                                          0x004E4942) + data
        return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body


def write(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    if isinstance(data, (dict, list)):
        data = (json.dumps(data, indent=1) + "\n").encode()
    elif isinstance(data, str):
        data = data.encode()
    with open(path, "wb") as f:
        f.write(data)


TRI = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]


def triangle(normals=False, material=None):
    g = Gltf()
    prim = {"attributes": {"POSITION": g.vec3(TRI)}}
    if normals:
        prim["attributes"]["NORMAL"] = g.vec3([(0, 0, 1)] * 3)
    if material is not None:
        prim["material"] = material
    g.node(mesh=g.mesh([prim]))
    g.scene([0])
    return g


def good():
    # A triangle with a data-URI buffer, no normals (generated), no material (glTF default).
    write(os.path.join(GOOD, "triangle.gltf"), triangle().json_with_buffer())

    # A .glb quad (indexed, UNSIGNED_SHORT) facing +Y, lifted to y = 2, with a material.
    g = Gltf()
    pos = g.vec3([(0, 0, 0), (1, 0, 0), (1, 0, -1), (0, 0, -1)])
    g.j["materials"] = [{"name": "blue", "pbrMetallicRoughness": {
        "baseColorFactor": [0.5, 0.25, 1.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.5}}]
    g.node(mesh=g.mesh([{"attributes": {"POSITION": pos},
                         "indices": g.indices([0, 1, 2, 0, 2, 3]), "material": 0}]),
           translation=[0, 2, 0])
    g.scene([0])
    write(os.path.join(GOOD, "quad.glb"), g.glb())

    # A strip (non-indexed), a fan (indexed, UNSIGNED_BYTE) and a line primitive (skipped).
    g = Gltf()
    strip = g.vec3([(0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0)])
    fan = g.vec3([(0, 0, 0), (1, 0, 0), (0, 1, 0), (-1, 0, 0), (0, -1, 0)])
    g.node(mesh=g.mesh([{"attributes": {"POSITION": strip}, "mode": 5},
                        {"attributes": {"POSITION": fan}, "mode": 6,
                         "indices": g.indices([0, 1, 2, 3, 4], UBYTE)},
                        {"attributes": {"POSITION": strip}, "mode": 1}]))
    g.scene([0])
    write(os.path.join(GOOD, "strip_fan.gltf"), g.json_with_buffer())

    # TRS hierarchy: parent T(10,0,0) R_y(90 deg) S(2), child T(0,1,0) with a triangle.
    g = triangle(normals=True)
    g.j["nodes"] = [{"translation": [10, 0, 0], "rotation": [0, 0.7071067811865476, 0,
                                                             0.7071067811865476],
                     "scale": [2, 2, 2], "children": [1]},
                    {"translation": [0, 1, 0], "mesh": 0}]
    write(os.path.join(GOOD, "trs_hierarchy.gltf"), g.json_with_buffer())

    # Matrix hierarchy with a mirror: parent = T(0,0,5) * S(-1,1,1), child = T(1,0,0).
    g = triangle()
    g.j["nodes"] = [{"matrix": [-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1], "children": [1]},
                    {"matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1, 0, 0, 1], "mesh": 0}]
    write(os.path.join(GOOD, "matrix_hierarchy.gltf"), g.json_with_buffer())

    # Textured quad: external buffer, a 4x4 RGB PNG whose URI needs percent-decoding, UV set 1
    # stored as normalized UNSIGNED_BYTE, a NEAREST / CLAMP / MIRRORED sampler; the same texture
    # is used as base colour and emissive (sRGB) and as metallic-roughness (linear).
    pixels = []
    for y in range(4):
        row = []
        for x in range(4):
            row += [128, 64, 255] if (x, y) == (0, 0) else [64 * x, 64 * y, 255]
        pixels.append(row)
    write(os.path.join(GOOD, "quad 4x4.png"), png(4, 4, pixels, 3))
    # 4096 x 4096, 1-bit palette (colour 0 = (10, 200, 30), colour 1 = white): 2 MiB of
    # indices deflate to ~2 KiB, and OIIO reads 48 MiB of RGB8 from it (~24000 per file
    # byte): the declared-size bound for PNG must allow the 24x expansion (image_oiio.hpp).
    def chunk(tag, data):
        c = struct.pack(">I", len(data)) + tag + data
        return c + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)
    rows = b"".join(b"\x00" + (b"\x80" if y == 4095 else b"\x00") + bytes(511)
                    for y in range(4096))
    write(os.path.join(GOOD, "palette_1bit_4096.png"),
          b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 4096, 4096, 1, 3, 0, 0, 0))
          + chunk(b"PLTE", bytes([10, 200, 30, 255, 255, 255]))
          + chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b""))
    g = Gltf()
    pos = g.vec3([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)])
    uv0 = g.vec2([(0, 1), (1, 1), (1, 0), (0, 0)])
    uv1 = g.accessor(bytes([0, 255, 255, 255, 255, 0, 0, 0]), UBYTE, 4, "VEC2", normalized=True)
    g.j["images"] = [{"uri": "quad%204x4.png"}]
    g.j["samplers"] = [{"magFilter": 9728, "wrapS": 33071, "wrapT": 33648}]
    g.j["textures"] = [{"source": 0, "sampler": 0}]
    g.j["materials"] = [{"name": "textured", "pbrMetallicRoughness": {
        "baseColorTexture": {"index": 0}, "metallicRoughnessTexture": {"index": 0, "texCoord": 1}},
        "emissiveTexture": {"index": 0}, "emissiveFactor": [1, 1, 1],
        "normalTexture": {"index": 0, "scale": 0.5}}]
    g.node(mesh=g.mesh([{"attributes": {"POSITION": pos, "TEXCOORD_0": uv0, "TEXCOORD_1": uv1},
                         "indices": g.indices([0, 1, 2, 0, 2, 3]), "material": 0}]))
    g.scene([0])
    write(os.path.join(GOOD, "quad.bin"), bytes(g.bin))
    write(os.path.join(GOOD, "textured_quad.gltf"), g.json_with_buffer("quad.bin"))

    # KHR_texture_transform on the textured quad: base colour rotated by pi/2 about the origin
    # with offset (0, 1) (uv -> (v, 1 - u)); emissive scaled and offset, its texCoord overridden
    # to set 1; metallic-roughness with all three and a non-uniform scale.
    g.j["extensionsUsed"] = g.j["extensionsRequired"] = ["KHR_texture_transform"]
    mat = g.j["materials"][0]
    mat["pbrMetallicRoughness"]["baseColorTexture"]["extensions"] = {
        "KHR_texture_transform": {"rotation": math.pi / 2, "offset": [0, 1]}}
    mat["emissiveTexture"]["extensions"] = {
        "KHR_texture_transform": {"scale": [0.5, 0.5], "offset": [0.5, 0], "texCoord": 1}}
    mat["pbrMetallicRoughness"]["metallicRoughnessTexture"]["extensions"] = {
        "KHR_texture_transform": {"rotation": 0.3, "scale": [2, 0.5], "offset": [0.25, -0.5]}}
    write(os.path.join(GOOD, "texture_transform.gltf"), g.json_with_buffer("quad.bin"))

    # KHR_mesh_quantization (as gltfpack writes it): SHORT positions (element stride 8) under a
    # node scale of 1/100, normalized BYTE normals (stride 4), normalized UNSIGNED_SHORT UVs.
    g = Gltf()
    g.j["extensionsUsed"] = g.j["extensionsRequired"] = ["KHR_mesh_quantization"]
    pts = [(0, 0, 0), (100, 0, 0), (0, 200, -50)]
    pos = g.accessor(b"".join(struct.pack("<3hxx", *p) for p in pts), SHORT, 3, "VEC3",
                     minmax=([0, 0, -50], [100, 200, 0]))
    g.j["bufferViews"][-1]["byteStride"] = 8
    nrm = g.accessor(b"".join(struct.pack("<3bx", *n) for n in [(0, 0, 127)] * 2 +
                              [(-127, 0, 0)]), BYTE, 3, "VEC3", normalized=True)
    g.j["bufferViews"][-1]["byteStride"] = 4
    uv = g.accessor(struct.pack("<6H", 0, 0, 65535, 0, 0, 32768), USHORT, 3, "VEC2",
                    normalized=True)
    g.node(mesh=g.mesh([{"attributes": {"POSITION": pos, "NORMAL": nrm, "TEXCOORD_0": uv}}]),
           scale=[0.01, 0.01, 0.01])
    g.scene([0])
    write(os.path.join(GOOD, "quantized.gltf"), g.json_with_buffer())

    # Materials: MASK with extensions, BLEND, and a primitive with none (the default material).
    g = Gltf()
    pos = g.vec3(TRI)
    g.j["extensionsUsed"] = ["KHR_materials_emissive_strength", "KHR_materials_specular",
                             "KHR_materials_ior", "KHR_lights_punctual", "KHR_materials_clearcoat"]
    g.j["extensionsRequired"] = ["KHR_materials_emissive_strength"]
    g.j["materials"] = [
        {"name": "mask", "alphaMode": "MASK", "alphaCutoff": 0.3, "doubleSided": True,
         "emissiveFactor": [1, 0.5, 0.25],
         "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 4},
                        "KHR_materials_specular": {"specularFactor": 0.5,
                                                   "specularColorFactor": [0.9, 0.8, 0.7]},
                        "KHR_materials_ior": {"ior": 1.33}}},
        {"name": "blend", "alphaMode": "BLEND",
         "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 0.5]}}]
    g.node(mesh=g.mesh([{"attributes": {"POSITION": pos}, "material": 0},
                        {"attributes": {"POSITION": pos}, "material": 1},
                        {"attributes": {"POSITION": pos}}]))
    g.scene([0])
    write(os.path.join(GOOD, "alpha_mask.gltf"), g.json_with_buffer())

    # Cameras: named node, unnamed node under a translated parent, unnamed node of a named camera.
    g = triangle()
    g.j["cameras"] = [{"type": "perspective", "perspective": {"yfov": 1.0, "znear": 0.1}},
                      {"type": "perspective", "perspective": {"yfov": 1.0, "znear": 0.1}},
                      {"name": "cam_b", "type": "perspective",
                       "perspective": {"yfov": 1.0, "znear": 0.1}}]
    g.j["nodes"] = [{"name": "eye", "camera": 0, "translation": [1, 2, 3]},
                    {"mesh": 0},
                    {"camera": 1, "translation": [0, 0, 10]},
                    {"translation": [0, 1, 0], "children": [2]},
                    {"camera": 2, "translation": [-4, 0, 0]}]
    g.j["scenes"] = [{"nodes": [3, 1, 0, 4]}]
    write(os.path.join(GOOD, "cameras.gltf"), g.json_with_buffer())

    # Area weighting: vertex 0 is shared by a triangle in z = 0 (twice-area 4, facing +z) and
    # one in x = 0 (twice-area 1, facing +x): its normal is (1, 0, 4) / sqrt(17).
    g = Gltf()
    pos = g.vec3([(0, 0, 0), (2, 0, 0), (0, 2, 0), (0, 1, 0), (0, 0, 1)])
    g.node(mesh=g.mesh([{"attributes": {"POSITION": pos},
                         "indices": g.indices([0, 1, 2, 0, 3, 4])}]))
    g.scene([0])
    write(os.path.join(GOOD, "fold.gltf"), g.json_with_buffer())

    # Tangent handedness: the same triangle with v decreasing along +y (w = +1) and with v
    # increasing along +y (mirrored UVs, w = -1).
    g = Gltf()
    pos = g.vec3(TRI)
    up = g.vec2([(0, 1), (1, 1), (0, 0)])
    down = g.vec2([(0, 0), (1, 0), (0, 1)])
    g.node(mesh=g.mesh([{"attributes": {"POSITION": pos, "TEXCOORD_0": up}},
                        {"attributes": {"POSITION": pos, "TEXCOORD_0": down}}]))
    g.scene([0])
    write(os.path.join(GOOD, "uv_handedness.gltf"), g.json_with_buffer())

    # Sparse positions: vertex 2 replaced by (0, 2, 0).
    g = triangle()
    iv = g.view(struct.pack("<B", 2) + b"\x00\x00\x00")
    vv = g.view(struct.pack("<3f", 0, 2, 0))
    g.j["accessors"][0]["sparse"] = {"count": 1, "indices": {"bufferView": iv, "componentType": UBYTE},
                                     "values": {"bufferView": vv}}
    g.j["accessors"][0]["max"] = [1, 2, 0]
    write(os.path.join(GOOD, "sparse.gltf"), g.json_with_buffer())


def bad():
    def tri_json(**kw):
        return triangle(**kw).json_with_buffer()

    def case(name, data):
        write(os.path.join(BAD, name), data)

    case("zero_bytes.gltf", b"")
    case("bad_json.gltf", '{"asset": {"version": "2.0"}, "nodes": [ {"mesh": 0 ')
    case("json_not_object.gltf", "[1, 2, 3]\n")
    case("no_asset_version.gltf", {"nodes": []})

    glb = triangle().glb()
    case("truncated.glb", glb[:12])
    js_len = struct.unpack("<I", glb[12:16])[0]
    cut = bytearray(glb[:20 + js_len // 2])
    struct.pack_into("<I", cut, 8, len(cut))
    case("truncated_chunk.glb", bytes(cut))
    cut = bytearray(glb[:-4])
    struct.pack_into("<I", cut, 8, len(cut))
    case("truncated_bin_chunk.glb", bytes(cut))
    case("bad_magic.glb", b"glTX" + glb[4:])
    v1 = bytearray(glb)
    struct.pack_into("<I", v1, 4, 1)
    case("glb_version_1.glb", bytes(v1))

    j = tri_json()
    j["buffers"][0]["uri"] = "data:application/octet-stream;base64,AAAA*!!!AAAA"
    case("invalid_base64.gltf", j)
    j = tri_json()
    j["buffers"][0]["uri"] = "data:application/octet-stream,AAAA"
    case("data_uri_not_base64.gltf", j)
    j = tri_json()
    j["buffers"][0]["byteLength"] += 4
    case("buffer_length_mismatch.gltf", j)

    for name, uri in [("missing_buffer.gltf", "missing.bin"),
                      ("uri_outside_folder.gltf", "../good/quad.bin"),
                      ("percent_encoded_outside.gltf", "%2E%2E/good/quad.bin"),
                      ("absolute_uri.gltf", "/etc/hostname"),
                      ("file_scheme_uri.gltf", "file:///etc/hostname"),
                      ("invalid_percent_escape.gltf", "quad%zz.bin"),
                      ("symlink_outside.gltf", "symlink_outside.bin")]:
        j = tri_json()
        j["buffers"][0]["uri"] = uri
        if name == "uri_outside_folder.gltf" or name == "percent_encoded_outside.gltf":
            j["buffers"][0]["byteLength"] = os.path.getsize(os.path.join(GOOD, "quad.bin"))
        case(name, j)
    link = os.path.join(BAD, "symlink_outside.bin")
    if os.path.lexists(link):
        os.remove(link)
    os.symlink("../good/quad.bin", link)

    def textured(uri):
        j = tri_json()
        j["images"] = [{"uri": uri}]
        j["textures"] = [{"source": 0}]
        j["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
        j["meshes"][0]["primitives"][0]["material"] = 0
        return j
    case("missing_image.gltf", textured("missing.png"))
    good_png = png(4, 4, [[255, 0, 0] * 4] * 4, 3)
    case("corrupt_texture.png", good_png[:45])
    case("corrupt_texture.gltf", textured("corrupt_texture.png"))
    flipped = bytearray(good_png)
    flipped[40] ^= 0x10  # inside the IDAT data: the chunk's CRC no longer matches
    case("corrupt_crc.png", bytes(flipped))
    case("corrupt_crc_texture.gltf", textured("corrupt_crc.png"))
    case("not_an_image.jpg", "this is not a JPEG file\n")
    case("texture_not_an_image.gltf", textured("not_an_image.jpg"))
    def chunk(tag, data):
        return (struct.pack(">I", len(data)) + tag + data +
                struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF))
    # A valid PNG container declaring 100000 x 100000 texels: refused before decoding.
    case("huge_texture.png", b"\x89PNG\r\n\x1a\n" +
         chunk(b"IHDR", struct.pack(">IIBBBBB", 100000, 100000, 8, 2, 0, 0, 0)) +
         chunk(b"IDAT", zlib.compress(b"\x00" * 64)) + chunk(b"IEND", b""))
    case("huge_texture.gltf", textured("huge_texture.png"))
    # Within the texel limit, but 4096 x 4096 RGB (48 MiB) cannot come out of a 60-byte PNG:
    # refused before the pixels are allocated (image_oiio.hpp).
    case("texture_declared_size.png", b"\x89PNG\r\n\x1a\n" +
         chunk(b"IHDR", struct.pack(">IIBBBBB", 4096, 4096, 8, 2, 0, 0, 0)) +
         chunk(b"IDAT", zlib.compress(b"\x00" * 64)) + chunk(b"IEND", b""))
    case("texture_declared_size.gltf", textured("texture_declared_size.png"))
    # An EXR texture (the fuzz-found header declaring 3801104x8 pixels in 1,999 bytes, a file
    # of this folder): refused from its header before OpenEXR allocates for it.
    case("texture_exr_declared_size.gltf", textured("exr_declared_size_beyond_file.exr"))
    case("image_outside_folder.gltf", textured("../good/quad%204x4.png"))
    j = textured("missing.png")
    j["textures"][0]["source"] = 5
    case("texture_source_out_of_range.gltf", j)
    j = textured("missing.png")
    j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["index"] = 3
    case("texture_out_of_range.gltf", j)
    j = textured("missing.png")
    j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["texCoord"] = 2
    case("texcoord_set_2.gltf", j)
    j = textured("missing.png")
    del j["images"][0]["uri"]
    j["images"][0]["bufferView"] = 7
    j["images"][0]["mimeType"] = "image/png"
    case("image_bufferview_out_of_range.gltf", j)
    j = textured("missing.png")
    j["samplers"] = [{"wrapS": 1234}]
    j["textures"][0]["sampler"] = 0
    case("bad_sampler_wrap.gltf", j)

    j = tri_json()
    j["accessors"][0]["count"] = 5
    case("accessor_out_of_range.gltf", j)
    j = tri_json()
    j["accessors"][0]["byteOffset"] = 8
    case("accessor_offset_out_of_range.gltf", j)
    j = tri_json()
    j["bufferViews"][0]["byteLength"] = 4096
    case("bufferview_out_of_range.gltf", j)
    j = tri_json()
    j["accessors"][0]["count"] = 2 ** 40
    case("huge_count.gltf", j)
    j = tri_json()
    j["accessors"].append({"componentType": FLOAT, "count": 2 ** 30, "type": "VEC3"})
    j["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 1
    case("huge_count_no_bufferview.gltf", j)
    j = tri_json()
    j["accessors"][0]["componentType"] = USHORT
    case("wrong_component_type.gltf", j)
    j = tri_json()
    j["accessors"][0]["type"] = "VEC2"
    case("wrong_type.gltf", j)
    j = tri_json()
    j["bufferViews"][0]["byteStride"] = 8
    case("bad_stride.gltf", j)
    j = tri_json()
    j["accessors"][0]["bufferView"] = 9
    case("accessor_bufferview_missing.gltf", j)
    j = tri_json()
    j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 4
    case("attribute_accessor_missing.gltf", j)

    g = triangle()
    g.j["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = g.accessor(
        bytes([0, 0, 255, 0, 0, 255]), UBYTE, 3, "VEC2")
    case("unnormalized_uv.gltf", g.json_with_buffer())
    g = triangle()
    g.j["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = g.vec3([(0, 0, 1)] * 2)
    case("attribute_count_mismatch.gltf", g.json_with_buffer())
    g = triangle()
    g.j["meshes"][0]["primitives"][0]["indices"] = g.indices([0, 1, 2, 0])
    case("index_count_not_multiple_3.gltf", g.json_with_buffer())
    g = triangle()
    g.j["meshes"][0]["primitives"][0]["indices"] = g.indices([0, 1, 7])
    case("index_out_of_range.gltf", g.json_with_buffer())
    g = triangle()
    g.j["meshes"][0]["primitives"][0]["indices"] = g.accessor(struct.pack("<3f", 0, 1, 2), FLOAT,
                                                              3, "SCALAR")
    case("float_indices.gltf", g.json_with_buffer())
    g = triangle()
    iv = g.view(struct.pack("<B", 9) + b"\x00\x00\x00")
    vv = g.view(struct.pack("<3f", 0, 2, 0))
    g.j["accessors"][0]["sparse"] = {"count": 1,
                                     "indices": {"bufferView": iv, "componentType": UBYTE},
                                     "values": {"bufferView": vv}}
    case("sparse_index_out_of_range.gltf", g.json_with_buffer())

    g = Gltf()
    g.node(mesh=g.mesh([{"attributes": {"POSITION": g.accessor(
        struct.pack("<9I", 0, 0, 0, 0x7F800000, 0, 0, 0, 0x3F800000, 0), FLOAT, 3, "VEC3")}}]))
    g.scene([0])
    case("inf_vertex.gltf", g.json_with_buffer())
    g = triangle()
    g.j["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = g.accessor(
        struct.pack("<9I", 0, 0, 0x3F800000, 0x7FC00000, 0, 0x3F800000, 0, 0, 0x3F800000), FLOAT,
        3, "VEC3")
    case("nan_normal.gltf", g.json_with_buffer())
    # 1e200 * 1e200 overflows to inf, and inf * 0 in the matrix product gives NaN.
    j = tri_json()
    j["nodes"] = [{"scale": [1e200, 1e200, 1e200], "children": [1]},
                  {"scale": [1e200, 1e200, 1e200], "mesh": 0}]
    case("nan_transform.gltf", j)
    j = tri_json()
    j["nodes"][0]["matrix"] = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0]
    case("matrix_wrong_size.gltf", j)
    j = tri_json()
    j["nodes"][0]["rotation"] = [0, 0, 0, 0]
    case("zero_quaternion.gltf", j)

    j = tri_json()
    j["nodes"] = [{"mesh": 0}, {"children": [2]}, {"children": [3]}, {"children": [1]}]
    case("node_cycle.gltf", j)
    j = tri_json()
    j["nodes"] = [{"children": [0], "mesh": 0}]
    case("node_own_child.gltf", j)
    j = tri_json()
    j["nodes"] = [{"children": [2]}, {"children": [2]}, {"mesh": 0}]
    j["scenes"][0]["nodes"] = [0, 1]
    case("node_two_parents.gltf", j)
    j = tri_json()
    j["nodes"][0]["children"] = [5]
    case("child_out_of_range.gltf", j)
    j = tri_json()
    j["scenes"][0]["nodes"] = [3]
    case("scene_node_out_of_range.gltf", j)
    j = tri_json()
    j["scene"] = 2
    case("default_scene_out_of_range.gltf", j)
    # Deeper than LoadOptions::max_node_depth (1024); test_scene.cpp also loads a 100000-level
    # chain generated at run time.
    j = tri_json()
    depth = 1100
    j["nodes"] = [{"children": [i + 1]} for i in range(depth - 1)] + [{"mesh": 0}]
    case("deep_hierarchy.gltf", json.dumps(j, separators=(",", ":")) + "\n")

    j = tri_json()
    j["nodes"][0]["mesh"] = 3
    case("mesh_out_of_range.gltf", j)
    j = tri_json()
    j["meshes"][0]["primitives"][0]["material"] = 2
    case("material_out_of_range.gltf", j)
    j = tri_json()
    j["materials"] = [{"alphaMode": "CUTOUT"}]
    j["meshes"][0]["primitives"][0]["material"] = 0
    case("bad_alpha_mode.gltf", j)
    j = textured("missing.png")
    j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["extensions"] = {
        "KHR_texture_transform": {"offset": [0, 1, 2]}}
    case("texture_transform_bad_offset.gltf", j)
    with open(os.path.join(GOOD, "quantized.gltf")) as f:
        j = json.load(f)
    j["accessors"][1]["normalized"] = False
    case("quantized_normal_not_normalized.gltf", j)
    j = tri_json()
    j["materials"] = [{"extensions": {"KHR_materials_ior": {"ior": "glass"}}}]
    j["meshes"][0]["primitives"][0]["material"] = 0
    case("extension_value_not_number.gltf", j)
    j = tri_json()
    j["meshes"][0]["primitives"][0]["mode"] = 9
    case("bad_mode.gltf", j)
    j = tri_json()
    j["meshes"][0]["primitives"][0]["attributes"] = {"NORMAL": 0}
    case("no_position.gltf", j)
    j = tri_json()
    j["meshes"][0]["primitives"][0]["mode"] = 0
    case("nothing_to_render.gltf", j)
    j = tri_json()
    j["scenes"][0]["nodes"] = []
    case("empty_scene.gltf", j)
    j = tri_json()
    j["extensionsUsed"] = j["extensionsRequired"] = ["KHR_draco_mesh_compression"]
    case("required_extension.gltf", j)

    # glTF 2.0 schema type errors (lib/src/gltf_schema.cpp): tinygltf would read each as the
    # property's default; the loader refuses it naming the JSON path.
    j = textured("missing.png")
    j["materials"][0]["pbrMetallicRoughness"] = [j["materials"][0]["pbrMetallicRoughness"]]
    case("pbr_not_object.gltf", j)
    j = textured("missing.png")
    j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["index"] = -1
    case("texture_index_negative.gltf", j)
    j = textured("missing.png")
    j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["index"] = 0.0
    case("texture_index_float.gltf", j)
    j = tri_json()
    j["accessors"][0]["count"] = "3"
    case("accessor_count_string.gltf", j)
    j = tri_json()
    del j["accessors"][0]["componentType"]
    case("accessor_component_type_missing.gltf", j)
    j = tri_json()
    j["nodes"] = [{"children": 1}, {"mesh": 0}]
    case("children_not_array.gltf", j)
    j = tri_json()
    j["nodes"][0]["extensions"] = ["KHR_lights_punctual"]
    case("extensions_not_object.gltf", j)
    j = tri_json()
    j["bufferViews"][0]["byteStride"] = 14
    case("stride_not_multiple_of_4.gltf", j)
    j = tri_json()
    j["materials"] = [{"pbrMetallicRoughness": {"baseColorFactor": [2, 0, 0, 1]}}]
    j["meshes"][0]["primitives"][0]["material"] = 0
    case("base_color_factor_out_of_range.gltf", j)
    j = tri_json()
    j["materials"] = [{"doubleSided": "yes"}]
    j["meshes"][0]["primitives"][0]["material"] = 0
    case("double_sided_not_boolean.gltf", j)
    j = tri_json()
    j["scenes"][0]["nodes"] = [0, 0]
    case("scene_node_twice.gltf", j)
    j = tri_json()
    j["asset"]["version"] = "3.0"
    case("asset_version_3.gltf", j)
    j = tri_json()
    j["cameras"] = [{"type": "perspective", "perspective": {"yfov": 0, "znear": 0.1}}]
    j["nodes"].append({"camera": 0})
    j["scenes"][0]["nodes"].append(1)
    case("camera_yfov_zero.gltf", j)


if __name__ == "__main__":
    good()
    bad()
