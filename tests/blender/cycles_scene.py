# Builds a diffuse test room in Blender, exports it with Blender's own glTF exporter and renders
# it with Cycles as an equirectangular panorama from the camera, so that tests/test_cycles.cpp
# can compare pano-bake's render of the exported file with Cycles' (issue 12: N bounces against
# Cycles with N diffuse bounces).
#
#   blender -b --factory-startup --python-exit-code 1 --python tests/blender/cycles_scene.py -- \
#       OUT_DIR/scene.gltf [--render OUT.exr] [--bounces N] [--samples S] [--seed K] \
#       [--size WxH] [--threads T]
#
# Writes OUT_DIR/scene.gltf + scene.bin (lights and camera included; Blender's default "Standard"
# lighting mode), OUT_DIR/scene.expect.json (the scene's numbers in glTF's frame and the Cycles
# settings used) and, with --render, a linear float RGB OpenEXR of the Cycles render.
#
# The scene (Blender frame: right-handed, +Z up, metres; glTF (x, y, z) = Blender (x, z, -y),
# which the exporter applies with export_yup=True):
#   - a 4 x 4 x 3 m box room (x, y in [-2, 2], z in [0, 3]) whose roof has a 2.8 x 2.6 m
#     skylight; a red-ish west wall (x = -2), a green-ish north wall (y = +2), grey otherwise;
#   - a 0.8 m block on the floor, in the sun patch, casting a shadow; the sun through the
#     skylight lights part of the floor, the block, and the red and green walls;
#   - one sun lamp (angle 0: a hard, delta sun; strength SUN_STRENGTH W/m^2);
#   - a camera (the eye) looking along Blender +Y = glTF -Z with Blender +Z = glTF +Y up.
# Every number is fixed: the same Blender gives the same export and, for a given seed, the same
# render.
#
# Materials. Cycles renders a Diffuse BSDF (roughness 0: Lambertian, albedo = its colour). The
# exporter only reads a Principled BSDF, so each material is exported first as a Principled BSDF
# (base colour = the albedo, metallic 0, roughness 1, IOR 1.5) plus a "glTF Material Output"
# group with Specular 0, which the exporter writes with export_original_specular=True as
# KHR_materials_specular {"specularFactor": 0}: panorelight's dielectric BRDF (shading.hpp) is
# then (1 - 0·F)·baseColor/π, pure Lambertian. (Without that group, Principled Specular 0 is
# exported as specularColorFactor [0, 0, 0] with specularFactor 1, which keeps the Schlick
# grazing term F = (1 - V·H)^5 in the glTF BRDF; and Cycles' Principled v1 diffuse is Disney's,
# not Lambertian.) After the export, each material's output is relinked to a Diffuse BSDF of the
# same colour for the render.
#
# Units: the sun of S W/m^2 is exported as 683·S lux; pano-bake (photometric units) reads it as
# intensity S/π, and Cycles renders a white Lambertian facing it at S/π: the same numbers by
# construction.
#
# Camera: exported as a perspective camera (the exporter skips panoramic ones; pano-bake uses
# only its position) and rendered as Cycles' equirectangular panorama (latitude ±90°, longitude
# ±180°), which centres its image on the camera's view direction (-Z local), +Y local up, its
# right to the right. With the camera looking along Blender +Y (glTF -Z), up Blender +Z
# (glTF +Y), that is panorelight's equirect: φ = 2π(x+0.5)/W - π,
# e = π/2 - π(y+0.5)/H, V = (sin φ cos e, sin e, -cos φ cos e) in glTF's frame (panorama.hpp).
# The pixel filter is a 0.01 px box, so each pixel is its centre's ray, as pano-bake traces it.
# The N = 0 render matches pano-bake's direct render to 1e-7 relative RMSE: orientation, scale
# and units agree by construction.
import json
import math
import os
import sys
import time

import addon_utils
import bpy
from mathutils import Euler, Vector

ROOM_HALF = 2.0  # x, y in [-2, 2] (Blender)
ROOM_HEIGHT = 3.0
SKYLIGHT = ((-1.2, 1.6), (-1.6, 1.0))  # x range, y range of the roof opening (Blender)
BLOCK_CENTRE = (-1.0, 0.7, 0.4)  # Blender
BLOCK_HALF = 0.4
CAMERA_POS = (0.3, -0.5, 1.3)  # Blender
SUN_STRENGTH = 3.0  # W/m^2
SUN_ROTATION = (math.radians(35.0), 0.0, math.radians(50.0))  # XYZ Euler; sun shines along -Z
# Albedos (linear).
FLOOR = (0.5, 0.5, 0.5)
CEILING = (0.75, 0.75, 0.75)
GREY_WALL = (0.65, 0.65, 0.65)
RED_WALL = (0.8, 0.35, 0.25)
GREEN_WALL = (0.3, 0.7, 0.4)
BLOCK = (0.75, 0.6, 0.25)


def to_gltf(v):
    """Blender (+Z up) to glTF (+Y up) coordinates, as the exporter's export_yup does."""
    return [v[0], v[2], -v[1]]


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    usage = ("usage: blender -b --factory-startup --python cycles_scene.py -- OUT_DIR/scene.gltf "
             "[--render OUT.exr] [--bounces N] [--samples S] [--seed K] [--size WxH] "
             "[--threads T]")
    if not argv or argv[0].startswith("--"):
        raise SystemExit(usage)
    opts = {"gltf": os.path.abspath(argv[0]), "render": None, "bounces": 0, "samples": 256,
            "seed": 0, "size": (128, 64), "threads": 2}
    rest = argv[1:]
    while rest:
        key = rest[0]
        if len(rest) < 2:
            raise SystemExit("cycles_scene.py: error: %s needs a value\n%s" % (key, usage))
        val = rest[1]
        rest = rest[2:]
        if key == "--render":
            opts["render"] = os.path.abspath(val)
        elif key in ("--bounces", "--samples", "--seed", "--threads"):
            opts[key[2:]] = int(val)
        elif key == "--size":
            w, h = val.lower().split("x")
            opts["size"] = (int(w), int(h))
        else:
            raise SystemExit("cycles_scene.py: error: unknown argument %s\n%s" % (key, usage))
    return opts


def clear_scene():
    """Factory startup has a cube, a camera and a light: remove every object and datablock."""
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    for coll in (bpy.data.meshes, bpy.data.materials, bpy.data.cameras, bpy.data.lights,
                 bpy.data.images, bpy.data.worlds, bpy.data.node_groups):
        for block in list(coll):
            coll.remove(block)


def gltf_output_group():
    """The exporter's "glTF Material Output" node group (as its importer creates it)."""
    g = bpy.data.node_groups.new("glTF Material Output", "ShaderNodeTree")
    g.inputs.new("NodeSocketFloat", "Occlusion")
    g.inputs.new("NodeSocketFloat", "Thickness").default_value = 0.0
    g.nodes.new("NodeGroupOutput")
    g.nodes.new("NodeGroupInput")
    g.inputs.new("NodeSocketFloat", "Specular").default_value = 1.0
    g.inputs.new("NodeSocketColor", "Specular Color").default_value = (1.0, 1.0, 1.0, 1.0)
    return g


def material(name, albedo, group):
    """Principled (for the exporter) and Diffuse (for Cycles) BSDFs of the same albedo."""
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    mat.use_backface_culling = False  # exported as doubleSided, as Cycles renders it
    nt = mat.node_tree
    colour = (albedo[0], albedo[1], albedo[2], 1.0)
    p = nt.nodes["Principled BSDF"]
    p.inputs["Base Color"].default_value = colour
    p.inputs["Metallic"].default_value = 0.0
    p.inputs["Roughness"].default_value = 1.0
    p.inputs["Specular"].default_value = 0.0
    p.inputs["IOR"].default_value = 1.5
    d = nt.nodes.new("ShaderNodeBsdfDiffuse")
    d.name = "Diffuse BSDF"
    d.inputs["Color"].default_value = colour
    d.inputs["Roughness"].default_value = 0.0
    settings = nt.nodes.new("ShaderNodeGroup")
    settings.node_tree = group
    settings.inputs["Specular"].default_value = 0.0
    return mat


def use_diffuse(mat):
    nt = mat.node_tree
    out = nt.nodes["Material Output"]
    nt.links.new(nt.nodes["Diffuse BSDF"].outputs["BSDF"], out.inputs["Surface"])


def add_mesh(name, verts, faces, mat):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    mesh.materials.append(mat)
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def quad_z(x0, x1, y0, y1, z, up):
    """An axis-aligned quad at height z, its normal +Z when up, else -Z."""
    q = [(x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z)]
    return q if up else q[::-1]


def build():
    group = gltf_output_group()
    mats = {n: material(n, c, group) for n, c in (
        ("Floor", FLOOR), ("Ceiling", CEILING), ("GreyWall", GREY_WALL), ("RedWall", RED_WALL),
        ("GreenWall", GREEN_WALL), ("Block", BLOCK))}

    h, t = ROOM_HALF, ROOM_HEIGHT
    add_mesh("Floor", quad_z(-h, h, -h, h, 0.0, True), [(0, 1, 2, 3)], mats["Floor"])
    # Roof: four quads around the skylight, facing down into the room.
    (sx0, sx1), (sy0, sy1) = SKYLIGHT
    roof = [quad_z(-h, h, -h, sy0, t, False), quad_z(-h, h, sy1, h, t, False),
            quad_z(-h, sx0, sy0, sy1, t, False), quad_z(sx1, h, sy0, sy1, t, False)]
    verts = [v for q in roof for v in q]
    add_mesh("Roof", verts, [tuple(range(4 * i, 4 * i + 4)) for i in range(4)], mats["Ceiling"])
    walls = {  # wound so their normals point into the room
        "WallSouth": ([(-h, -h, 0), (-h, -h, t), (h, -h, t), (h, -h, 0)], "GreyWall"),
        "WallNorth": ([(h, h, 0), (h, h, t), (-h, h, t), (-h, h, 0)], "GreenWall"),
        "WallWest": ([(-h, h, 0), (-h, h, t), (-h, -h, t), (-h, -h, 0)], "RedWall"),
        "WallEast": ([(h, -h, 0), (h, -h, t), (h, h, t), (h, h, 0)], "GreyWall"),
    }
    for name, (quad, m) in walls.items():
        add_mesh(name, quad, [(0, 1, 2, 3)], mats[m])

    cx, cy, cz = BLOCK_CENTRE
    b = BLOCK_HALF
    verts = [(cx + sx * b, cy + sy * b, cz + sz * b) for sz in (-1, 1) for sy in (-1, 1)
             for sx in (-1, 1)]
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    add_mesh("Block", verts, faces, mats["Block"])

    cam_data = bpy.data.cameras.new("Eye")
    cam_data.type = "PERSP"  # the exporter writes no panoramic camera; PANO for the render
    cam_data.cycles.panorama_type = "EQUIRECTANGULAR"
    cam_data.cycles.latitude_min = -math.pi / 2
    cam_data.cycles.latitude_max = math.pi / 2
    cam_data.cycles.longitude_min = -math.pi
    cam_data.cycles.longitude_max = math.pi
    cam_data.clip_start = 0.01
    cam_data.clip_end = 1000.0
    cam = bpy.data.objects.new("Eye", cam_data)
    cam.location = CAMERA_POS
    cam.rotation_euler = Euler((math.radians(90.0), 0.0, 0.0), "XYZ")  # looks along +Y (Blender)
    bpy.context.scene.collection.objects.link(cam)
    bpy.context.scene.camera = cam

    sun_data = bpy.data.lights.new("Sun", type="SUN")
    sun_data.energy = SUN_STRENGTH
    sun_data.angle = 0.0  # a hard sun: a delta light, as pano-bake's directional light
    sun_data.color = (1.0, 1.0, 1.0)
    sun_data.cycles.cast_shadow = True
    sun = bpy.data.objects.new("Sun", sun_data)
    sun.location = (0.0, 0.0, 10.0)  # irrelevant to a sun; only its rotation matters
    sun.rotation_euler = Euler(SUN_ROTATION, "XYZ")
    bpy.context.scene.collection.objects.link(sun)

    # A black world: nothing comes in through the skylight but the sun.
    world = bpy.data.worlds.new("Black")
    world.use_nodes = True
    bg = world.node_tree.nodes["Background"]
    bg.inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
    bg.inputs["Strength"].default_value = 0.0
    bpy.context.scene.world = world
    return mats


def cycles_settings(opts):
    """Cycles: N diffuse bounces; plain path tracing (no denoiser, clamp or threshold); EXR."""
    s = bpy.context.scene
    n = opts["bounces"]
    s.render.engine = "CYCLES"
    c = s.cycles
    c.device = "CPU"
    c.samples = opts["samples"]
    c.seed = opts["seed"]
    c.use_animated_seed = False
    c.use_adaptive_sampling = False
    c.use_denoising = False
    c.use_guiding = False
    c.max_bounces = n
    c.diffuse_bounces = n
    c.glossy_bounces = 0
    c.transmission_bounces = 0
    c.volume_bounces = 0
    c.transparent_max_bounces = 0
    c.min_light_bounces = 0
    c.min_transparent_bounces = 0
    c.caustics_reflective = False
    c.caustics_refractive = False
    c.sample_clamp_direct = 0.0
    c.sample_clamp_indirect = 0.0
    c.light_sampling_threshold = 0.0
    c.pixel_filter_type = "BOX"
    c.filter_width = 0.01  # the minimum: each pixel is its centre's ray
    r = s.render
    r.resolution_x, r.resolution_y = opts["size"]
    r.resolution_percentage = 100
    r.pixel_aspect_x = r.pixel_aspect_y = 1.0
    r.film_transparent = False
    r.use_motion_blur = False
    r.use_compositing = False
    r.use_sequencer = False
    r.threads_mode = "FIXED"
    r.threads = opts["threads"]
    v = s.view_settings
    v.view_transform = "Standard"
    v.look = "None"
    v.exposure = 0.0
    v.gamma = 1.0
    s.display_settings.display_device = "sRGB"
    s.sequencer_colorspace_settings.name = "Linear"
    im = r.image_settings
    im.file_format = "OPEN_EXR"
    im.color_mode = "RGB"
    im.color_depth = "32"
    im.exr_codec = "ZIP"
    im.use_preview = False
    return {"engine": "CYCLES", "device": "CPU", "samples": c.samples, "seed": c.seed,
            "adaptive_sampling": False, "denoising": False, "max_bounces": n,
            "diffuse_bounces": n, "glossy_bounces": 0, "transmission_bounces": 0,
            "volume_bounces": 0, "transparent_max_bounces": 0, "clamp_direct": 0.0,
            "clamp_indirect": 0.0, "light_sampling_threshold": 0.0, "pixel_filter": "BOX",
            "filter_width": c.filter_width, "film_transparent": False,
            "view_transform": v.view_transform, "look": v.look, "exposure": v.exposure,
            "size": list(opts["size"]), "threads": opts["threads"],
            "output": "OpenEXR float32 RGB, linear"}


def expected(version, settings):
    toward_sun = Euler(SUN_ROTATION, "XYZ").to_matrix() @ Vector((0.0, 0.0, 1.0))
    return {
        "blender_version": bpy.app.version_string,
        "exporter_version": version,
        "frame": "glTF (+Y up, metres)",
        "camera": {"name": "Eye", "position": to_gltf(CAMERA_POS)},
        "sun": {"name": "Sun", "strength_w_m2": SUN_STRENGTH,
                "toward_light": to_gltf(list(toward_sun)),
                "intensity": SUN_STRENGTH / math.pi},
        "cycles": settings,
    }


def main():
    opts = parse_args()
    out_dir = os.path.dirname(opts["gltf"])
    os.makedirs(out_dir, exist_ok=True)
    version = "unknown"
    for mod in addon_utils.modules():
        if mod.__name__ == "io_scene_gltf2":
            version = ".".join(str(v) for v in mod.bl_info["version"])
    print("cycles_scene.py: Blender %s, glTF exporter (io_scene_gltf2) %s"
          % (bpy.app.version_string, version))

    clear_scene()
    mats = build()
    settings = cycles_settings(opts)
    bpy.ops.export_scene.gltf(
        filepath=opts["gltf"],
        export_format="GLTF_SEPARATE",
        export_cameras=True,
        export_lights=True,
        convert_lighting_mode="SPEC",
        export_original_specular=True,
        export_yup=True,
        export_apply=True,
        export_animations=False,
        export_extras=False,
        check_existing=False,
    )
    print("cycles_scene.py: wrote " + opts["gltf"])

    if opts["render"]:
        for m in mats.values():
            use_diffuse(m)
        bpy.context.scene.camera.data.type = "PANO"
        bpy.context.scene.render.filepath = opts["render"]
        t0 = time.time()
        bpy.ops.render.render(write_still=True)
        settings["render_seconds"] = round(time.time() - t0, 2)
        if not os.path.exists(opts["render"]):
            raise RuntimeError("Cycles wrote no " + opts["render"])
        print("cycles_scene.py: rendered %s (%d diffuse bounces, %d samples, seed %d) in %.1f s"
              % (opts["render"], opts["bounces"], opts["samples"], opts["seed"],
                 settings["render_seconds"]))

    stem = os.path.splitext(opts["gltf"])[0]
    with open(stem + ".expect.json", "w") as f:
        json.dump(expected(version, settings), f, indent=2, sort_keys=True)
        f.write("\n")


try:
    main()
except SystemExit:
    raise
except BaseException:  # any failure: a non-zero exit, not Blender's interactive fallback
    import traceback

    traceback.print_exc()
    sys.exit(1)
