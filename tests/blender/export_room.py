# Builds a small room from nothing in Blender and exports it with Blender's own glTF exporter,
# so that tests/test_blender.cpp can bake a file exactly as a Blender user would hand it over.
#
#   blender -b --factory-startup --python tests/blender/export_room.py -- OUT_DIR/room.gltf \
#       [--lighting-mode SPEC|COMPAT|RAW]
#
# Writes OUT_DIR/room.gltf, room.bin, checker.png (the floor texture) and room.expect.json: what
# the scene holds, computed here from the script's own numbers (not read back from the
# exporter), in glTF's frame, for the test to compare against what panorelight reads.
#
# The scene (Blender frame: right-handed, +Z up, metres; glTF's is +Y up: (x, y, z)_blender ->
# (x, z, -y)_glTF, which the exporter applies with export_yup=True, the default):
#   - a 6 x 6 m floor at z = 0 with a generated 8 x 8 checker image texture (two colours);
#   - four 3 m walls; no roof, so the sun gets in from above;
#   - a 0.8 m box on the floor;
#   - a camera at 1.2 m in the middle of the room;
#   - one sun lamp (strength SUN_STRENGTH W/m^2) and one point lamp (power POINT_POWER W).
# Every number is fixed, so the export is the same bytes on every run of the same Blender.
#
# Blender -> glTF light units, as the exporter that ships with Debian 12's Blender 3.4.1 applies
# them ("Khronos glTF Blender I/O" 3.4.50; io_scene_gltf2/blender/exp/
# gltf2_blender_gather_lights.py, PBR_WATTS_TO_LUMENS = 683 in blender/com/
# gltf2_blender_conversion.py). The operator's option is `convert_lighting_mode`:
#
#   mode (option value)          sun, strength S W/m^2       point or spot, power P W
#   Standard (SPEC, the default)  intensity = 683 * S  (lux)  intensity = 683 * P / (4 pi) (cd)
#   Unitless (COMPAT)             intensity = S               intensity = P / (4 pi)
#   Raw (RAW, deprecated)         intensity = S               intensity = P
#
# Spot lamps are treated as points (their power is not concentrated into the cone); the cone
# goes to spot.outerConeAngle = spot_size / 2 and innerConeAngle = outer * (1 - spot_blend).
# When a lamp uses Cycles nodes, the Emission node's Strength replaces S (sun) and a Light
# Falloff node's Strength / (4 pi) replaces P / (4 pi) (point, spot); this script's lamps use no
# nodes. Area and hemi lamps are not exported. `color` is the lamp's colour as is; `range` only
# when "custom distance" is on. The file does not record which mode was used.
import json
import math
import os
import sys

import addon_utils
import bpy
from mathutils import Euler, Vector

ROOM_HALF = 3.0  # floor spans x, y in [-3, 3] (Blender)
WALL_HEIGHT = 3.0
BOX_CENTRE = (1.3, -1.1, 0.4)  # Blender
BOX_HALF = 0.4
CAMERA_POS = (0.0, 0.0, 1.2)  # Blender
SUN_STRENGTH = 3.0  # W/m^2
SUN_ROTATION = (math.radians(35.0), 0.0, math.radians(30.0))  # XYZ Euler; sun shines along -Z
POINT_POWER = 200.0  # W
POINT_POS = (-1.2, 1.4, 2.2)  # Blender
CHECKER_N = 8  # squares per side
CHECKER_PX = 64  # image size
# sRGB 8-bit colours of the checker's squares (the PNG stores these; glTF base colour textures
# are sRGB-encoded).
CHECKER_A = (230, 64, 38)
CHECKER_B = (38, 90, 204)
WALL_COLOUR = (0.7, 0.7, 0.7)  # linear
BOX_COLOUR = (0.8, 0.4, 0.1)  # linear


def to_gltf(v):
    """Blender (+Z up) to glTF (+Y up) coordinates, as the exporter's export_yup does."""
    return [v[0], v[2], -v[1]]


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if not argv:
        raise SystemExit("usage: blender -b --factory-startup --python export_room.py -- "
                         "OUT_DIR/room.gltf [--lighting-mode SPEC|COMPAT|RAW]")
    out = os.path.abspath(argv[0])
    mode = "SPEC"
    rest = argv[1:]
    while rest:
        if rest[0] == "--lighting-mode" and len(rest) >= 2 and rest[1] in ("SPEC", "COMPAT", "RAW"):
            mode = rest[1]
            rest = rest[2:]
        else:
            raise SystemExit("export_room.py: error: unknown argument " + rest[0])
    return out, mode


def clear_scene():
    """Factory startup has a cube, a camera and a light: remove every object and datablock."""
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    for coll in (bpy.data.meshes, bpy.data.materials, bpy.data.cameras, bpy.data.lights,
                 bpy.data.images):
        for block in list(coll):
            coll.remove(block)


def add_mesh(name, verts, faces, material, uvs=None):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    if uvs is not None:
        layer = mesh.uv_layers.new(name="UVMap")
        for poly in mesh.polygons:
            for li in poly.loop_indices:
                layer.data[li].uv = uvs[mesh.loops[li].vertex_index]
    mesh.materials.append(material)
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def principled_material(name, colour):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    bsdf = mat.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (colour[0], colour[1], colour[2], 1.0)
    bsdf.inputs["Roughness"].default_value = 0.9
    return mat, bsdf


def checker_image(path):
    img = bpy.data.images.new("checker", CHECKER_PX, CHECKER_PX, alpha=False)
    sq = CHECKER_PX // CHECKER_N
    px = []
    for y in range(CHECKER_PX):
        for x in range(CHECKER_PX):
            c = CHECKER_A if ((x // sq) + (y // sq)) % 2 == 0 else CHECKER_B
            px.extend((c[0] / 255.0, c[1] / 255.0, c[2] / 255.0, 1.0))
    img.pixels = px  # a byte image's pixels are its stored (sRGB-encoded) values
    img.filepath_raw = path
    img.file_format = "PNG"
    img.save()
    return img


def build(out_dir):
    floor_mat, floor_bsdf = principled_material("Floor", (1.0, 1.0, 1.0))
    tex = floor_mat.node_tree.nodes.new("ShaderNodeTexImage")
    tex.image = checker_image(os.path.join(out_dir, "checker.png"))
    tex.interpolation = "Closest"  # exported as NEAREST filters: crisp squares in the albedo
    floor_mat.node_tree.links.new(tex.outputs["Color"], floor_bsdf.inputs["Base Color"])
    wall_mat, _ = principled_material("Wall", WALL_COLOUR)
    box_mat, _ = principled_material("Box", BOX_COLOUR)

    h, t = ROOM_HALF, WALL_HEIGHT
    add_mesh("Floor", [(-h, -h, 0), (h, -h, 0), (h, h, 0), (-h, h, 0)], [(0, 1, 2, 3)], floor_mat,
             uvs=[(0, 0), (1, 0), (1, 1), (0, 1)])
    walls = {
        "WallSouth": [(-h, -h, 0), (-h, -h, t), (h, -h, t), (h, -h, 0)],
        "WallNorth": [(h, h, 0), (h, h, t), (-h, h, t), (-h, h, 0)],
        "WallWest": [(-h, h, 0), (-h, h, t), (-h, -h, t), (-h, -h, 0)],
        "WallEast": [(h, -h, 0), (h, -h, t), (h, h, t), (h, h, 0)],
    }
    for name, quad in walls.items():  # faces wound so their normals point into the room
        add_mesh(name, quad, [(0, 1, 2, 3)], wall_mat)

    cx, cy, cz = BOX_CENTRE
    b = BOX_HALF
    verts = [(cx + sx * b, cy + sy * b, cz + sz * b) for sz in (-1, 1) for sy in (-1, 1)
             for sx in (-1, 1)]
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    add_mesh("Box", verts, faces, box_mat)

    cam_data = bpy.data.cameras.new("RoomCamera")
    cam = bpy.data.objects.new("RoomCamera", cam_data)
    cam.location = CAMERA_POS
    cam.rotation_euler = Euler((math.radians(90.0), 0.0, 0.0), "XYZ")  # looks along +Y (Blender)
    bpy.context.scene.collection.objects.link(cam)
    bpy.context.scene.camera = cam

    sun_data = bpy.data.lights.new("Sun", type="SUN")
    sun_data.energy = SUN_STRENGTH
    sun = bpy.data.objects.new("Sun", sun_data)
    sun.location = (0.0, 0.0, 10.0)  # irrelevant to a sun; only its rotation matters
    sun.rotation_euler = Euler(SUN_ROTATION, "XYZ")
    bpy.context.scene.collection.objects.link(sun)

    point_data = bpy.data.lights.new("Bulb", type="POINT")
    point_data.energy = POINT_POWER
    point_data.shadow_soft_size = 0.0
    point = bpy.data.objects.new("Bulb", point_data)
    point.location = POINT_POS
    bpy.context.scene.collection.objects.link(point)

    toward_sun = Euler(SUN_ROTATION, "XYZ").to_matrix() @ Vector((0.0, 0.0, 1.0))
    return [list(toward_sun)]


def expected(toward_sun_blender, mode, version):
    def conv(kind, value):
        if mode == "RAW":
            return value
        v = value if kind == "sun" else value / (4.0 * math.pi)
        return v * 683.0 if mode == "SPEC" else v

    return {
        "exporter_version": version,
        "lighting_mode": mode,
        "frame": "glTF (+Y up, metres)",
        "room_half": ROOM_HALF,
        "wall_height": WALL_HEIGHT,
        "box_centre": to_gltf(BOX_CENTRE),
        "box_half": BOX_HALF,
        "camera": {"name": "RoomCamera", "position": to_gltf(CAMERA_POS)},
        "checker": {"n": CHECKER_N, "srgb8": [list(CHECKER_A), list(CHECKER_B)]},
        "sun": {"name": "Sun", "strength_w_m2": SUN_STRENGTH,
                "toward_light": to_gltf(toward_sun_blender),
                "gltf_intensity": conv("sun", SUN_STRENGTH)},
        "point": {"name": "Bulb", "power_w": POINT_POWER, "position": to_gltf(POINT_POS),
                  "gltf_intensity": conv("point", POINT_POWER)},
    }


def main():
    out, mode = parse_args()
    out_dir = os.path.dirname(out)
    os.makedirs(out_dir, exist_ok=True)
    version = "unknown"
    for mod in addon_utils.modules():
        if mod.__name__ == "io_scene_gltf2":
            version = ".".join(str(v) for v in mod.bl_info["version"])
    print("export_room.py: Blender %s, glTF exporter (io_scene_gltf2) %s, lighting mode %s"
          % (bpy.app.version_string, version, mode))

    clear_scene()
    (toward_sun,) = build(out_dir)
    bpy.ops.export_scene.gltf(
        filepath=out,
        export_format="GLTF_SEPARATE",
        export_cameras=True,
        export_lights=True,
        convert_lighting_mode=mode,
        export_yup=True,
        export_apply=True,
        export_animations=False,
        export_extras=False,
        check_existing=False,
    )
    stem = os.path.splitext(out)[0]
    with open(stem + ".expect.json", "w") as f:
        json.dump(expected(toward_sun, mode, version), f, indent=2, sort_keys=True)
        f.write("\n")
    print("export_room.py: wrote " + out)


try:
    main()
except SystemExit:
    raise
except BaseException as e:  # any failure: a non-zero exit, not Blender's interactive fallback
    import traceback

    traceback.print_exc()
    sys.exit(1)
