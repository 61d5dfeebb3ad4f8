# Blender as an external renderer of ssaoval (reports/README.md, "Your own
# AO"): the AO pass of Cycles (a path tracer) or of EEVEE (a real-time
# engine's screen-space AO) for the camera ssaoval gives, written as a
# one-channel EXR, its render time beside it as JSON.
#
#   blender -b --factory-startup --python-exit-code 1 -P blender_ao.py -- \
#       --engine cycles|eevee --scene S.gltf --out OUT --look-from X,Y,Z --look-at X,Y,Z \
#       --up X,Y,Z --yfov RAD --near N --far F --width W --height H --radius R \
#       [--samples N] [--distance D] [--seed S]
#
# Writes OUT.exr (channel R: AO, 1 = unoccluded; Z: the depth of each
# pixel's first surface, Blender's) and OUT.json: the render
# alone (not Blender's start or the scene's import) by the wall clock
# (render_seconds) and by the process's CPU time (render_cpu_seconds: every
# thread's, llvmpipe's under EEVEE too; the clock the suite's own SSAO is
# timed by on llvmpipe, and one that waiting for other processes does not
# inflate). Coordinates are glTF's (+Y up); Blender's importer turns
# them to +Z up, and so does this script for the camera.
import argparse
import json
import math
import sys
import time

import bpy
import numpy
from mathutils import Matrix, Vector

# Debian 12's Blender 3.4 glTF importer still says numpy.bool, which
# Debian's numpy 1.24 no longer has: the alias it meant, back.
if not hasattr(numpy, "bool"):
    numpy.bool = bool


def args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog="blender_ao.py")
    p.add_argument("--engine", choices=["cycles", "eevee"], required=True)
    for k in ("scene", "out", "look-from", "look-at", "up"):
        p.add_argument("--" + k, required=True)
    for k in ("yfov", "near", "far", "radius"):
        p.add_argument("--" + k, type=float, required=True)
    p.add_argument("--width", type=int, required=True)
    p.add_argument("--height", type=int, required=True)
    p.add_argument("--samples", type=int, default=64)
    p.add_argument("--distance", type=float, default=1.0,
                   help="the AO distance, in multiples of --radius (EEVEE's gtao_distance)")
    p.add_argument("--seed", type=int, default=1)
    return p.parse_args(argv)


def to_blender(v):
    """glTF +Y up to Blender +Z up, as io_import_scene_gltf2 converts."""
    x, y, z = (float(c) for c in v.split(","))
    return Vector((x, -z, y))


def place_camera(a, scene):
    eye, at, up = to_blender(a.look_from), to_blender(a.look_at), to_blender(a.up)
    f = (at - eye).normalized()
    r = f.cross(up).normalized()
    u = r.cross(f)
    # Blender's camera looks down its -Z with +Y up.
    rot = Matrix((r, u, -f)).transposed()
    data = bpy.data.cameras.new("ssaoval")
    data.sensor_fit = "VERTICAL"
    data.angle_y = a.yfov
    data.clip_start, data.clip_end = a.near, a.far
    cam = bpy.data.objects.new("ssaoval", data)
    cam.matrix_world = Matrix.Translation(eye) @ rot.to_4x4()
    scene.collection.objects.link(cam)
    scene.camera = cam


def main():
    a = args()
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=a.scene)
    scene = bpy.context.scene
    place_camera(a, scene)
    scene.render.resolution_x, scene.render.resolution_y = a.width, a.height
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = False
    scene.view_settings.view_transform = "Standard"
    if scene.world is None:
        scene.world = bpy.data.worlds.new("ssaoval")
    layer = scene.view_layers[0]
    layer.use_pass_ambient_occlusion = True
    # The depth of each pixel's primary hit beside it (channel Z): the suite
    # compares it with the reference's and counts, not scores, the pixels
    # whose first surface is another (sub-pixel fins, an importer's own
    # tessellation).
    layer.use_pass_z = True
    if a.engine == "cycles":
        scene.render.engine = "CYCLES"
        scene.cycles.device = "CPU"
        scene.cycles.samples = a.samples
        scene.cycles.use_adaptive_sampling = False
        scene.cycles.use_denoising = False
        scene.cycles.seed = a.seed
        # A pixel is the ray through its centre, as the reference's: the
        # narrowest filter Cycles has, not its 1.5-pixel Blackman-Harris.
        scene.cycles.filter_width = 0.01
        scene.world.light_settings.distance = a.radius
    else:
        scene.render.engine = "BLENDER_EEVEE"
        scene.eevee.use_gtao = True
        scene.eevee.gtao_distance = a.radius * a.distance
        scene.eevee.taa_render_samples = a.samples
        scene.render.filter_size = 0.01
    # The AO pass alone, through the compositor, to a float EXR.
    scene.use_nodes = True
    tree = scene.node_tree
    for n in list(tree.nodes):
        tree.nodes.remove(n)
    rl = tree.nodes.new("CompositorNodeRLayers")
    comp = tree.nodes.new("CompositorNodeComposite")
    tree.links.new(rl.outputs["AO"], comp.inputs["Image"])
    tree.links.new(rl.outputs["Depth"], comp.inputs["Z"])
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.use_zbuffer = True
    scene.render.image_settings.color_mode = "RGB"
    scene.render.image_settings.color_depth = "32"
    scene.render.filepath = a.out + ".exr"
    scene.render.use_file_extension = False
    t0, c0 = time.perf_counter(), time.process_time()
    bpy.ops.render.render(write_still=True)
    seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
    with open(a.out + ".json", "w") as f:
        json.dump({"render_seconds": seconds, "render_cpu_seconds": cpu, "engine": a.engine,
                   "samples": a.samples, "blender": bpy.app.version_string}, f)


main()
