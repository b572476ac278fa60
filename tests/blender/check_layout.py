"""Run inside Blender (blender -b --factory-startup --python check_layout.py -- ADDON_DIR TAKE LAYOUT K PNG):
the add-on blender/optimark_layout.py, headless, on a take of optimark's rig. Prints one line per
check and "BLENDER_LAYOUT_OK" at the end; an AssertionError (exit code 1) otherwise.

- The add-on registers File > Import > optimark layout (.json).
- With the take's mesh active, the operator places the layout's K markers as empties named after
  them, one colour per region (optimark's region colours), each on its nearest vertex.
- Parented to their vertices, they ride the face: at a keyframe each empty is where its vertex
  is in the evaluated (shape-keyed) mesh.
- A file that is not a layout is refused with a message naming it, and nothing is added.
- The picture: the take's mesh (triangulated in the picture plane for rendering) with the
  markers as coloured dots, rendered by Cycles on the CPU to PNG (the README's screenshot).
"""
import os
import sys

import numpy
numpy.bool = bool  # Debian 12's Blender 3.4 importer uses numpy.bool, which numpy 1.24 removed

import bmesh  # noqa: E402
import bpy  # noqa: E402
from mathutils import Vector  # noqa: E402
from mathutils.geometry import delaunay_2d_cdt  # noqa: E402

addon_dir, take, layout, k, png = sys.argv[sys.argv.index("--") + 1:]
k = int(k)
sys.path.insert(0, addon_dir)
import optimark_layout  # noqa: E402

said = []


def say(line):  # printed now and again at the end (Cycles' progress lines come between)
    said.append(line)
    print(line)


bpy.ops.wm.read_factory_settings(use_empty=True)
optimark_layout.register()
assert hasattr(bpy.ops.import_scene, "optimark_layout")
assert optimark_layout.menu_func in bpy.types.TOPBAR_MT_file_import._dyn_ui_initialize()
say("add-on: File > Import > optimark layout (.json) registered")

bpy.ops.import_scene.gltf(filepath=take)
face = [o for o in bpy.context.scene.objects if o.type == "MESH"]
assert len(face) == 1, face
face = face[0]
for kb in face.data.shape_keys.key_blocks[1:]:
    kb.slider_min, kb.slider_max = -10.0, 10.0  # as check_rig.py: the importer leaves 0..1

# Faces for the picture: the rig of a capture without --mesh is its markers (points); a Delaunay
# triangulation in the front plane (Blender x, z), without its long border slivers, makes them
# a surface. bmesh keeps the shape keys.
co = [v.co.copy() for v in face.data.vertices]
_, _, tris, _, _, _ = delaunay_2d_cdt([Vector((c.x, c.z)) for c in co], [], [], 0, 1e-9)
lengths = sorted((co[t[a]] - co[t[(a + 1) % 3]]).length for t in tris for a in range(3))
longest = 2.5 * lengths[len(lengths) // 2]
bm = bmesh.new()
bm.from_mesh(face.data)
bm.verts.ensure_lookup_table()
for t in tris:
    if all((co[t[a]] - co[t[(a + 1) % 3]]).length <= longest for a in range(3)):
        bm.faces.new([bm.verts[i] for i in t])
bm.to_mesh(face.data)
bm.free()
say(f"picture: {len(face.data.polygons)} triangles over {len(co)} vertices")

# A file that is no layout: refused, named, nothing added.
bad = os.path.join(os.path.dirname(png), "not_a_layout.json")
with open(bad, "w") as f:
    f.write('{"markers": []}')
before = len(bpy.data.objects)
try:
    optimark_layout.import_layout(bpy.context, bad)
    raise AssertionError("a file without a layout was read")
except optimark_layout.LayoutError as e:
    assert "not_a_layout.json" in str(e) and "layout" in str(e), str(e)
    say(f"refused: {e}")
assert len(bpy.data.objects) == before
for o in bpy.context.scene.objects:
    o.select_set(False)
bpy.context.view_layer.objects.active = face
try:  # the operator reports the error (a RuntimeError when run from a script) and adds nothing
    bpy.ops.import_scene.optimark_layout(filepath=bad)
    raise AssertionError("the operator read a file without a layout")
except RuntimeError as e:
    assert "not_a_layout.json" in str(e), str(e)
assert len(bpy.data.objects) == before

# The layout on the face, through the operator as a user runs it.
bpy.context.view_layer.objects.active = face
assert bpy.ops.import_scene.optimark_layout(filepath=layout, dot_radius_mm=2.5) == {"FINISHED"}
markers, regions = optimark_layout.read_layout(layout)
empties = [o for o in bpy.context.scene.objects if o.type == "EMPTY"]
assert len(empties) == len(markers) == k, (len(empties), len(markers), k)
assert sorted(e.name for e in empties) == sorted(m[0] for m in markers)
by_name = {e.name: e for e in empties}
for name, region, _ in markers:
    e = by_name[name]
    assert e["optimark_region"] == region
    want = optimark_layout.region_colour(regions.index(region))
    assert all(abs(a - b) < 1e-6 for a, b in zip(e.color, want)), (name, tuple(e.color), want)
    assert e.parent == face and e.parent_type == "VERTEX"
assert len({tuple(e.color) for e in empties}) == len({m[1] for m in markers})
# The first region's colour by hand (svg/drawing.hpp cluster_colour(0): hue 0, lightness 0.45,
# saturation 0.70: chroma 0.63, so r = 0.135 + 0.63, g = b = 0.135), #c32222 in the SVG.
assert all(abs(a - b) < 1e-9 for a, b in zip(optimark_layout.region_colour(0), (0.765, 0.135, 0.135, 1.0)))
say(f"layout: {len(empties)} empties in {len({m[1] for m in markers})} region colours, "
      f"nearest vertex {max(e['optimark_distance_mm'] for e in empties):.3f} mm away at most")

# They ride the face: at every keyframe, each empty is at its vertex of the evaluated mesh.
scene = bpy.context.scene
action = face.data.shape_keys.animation_data.action
times = sorted({p.co[0] for c in action.fcurves for p in c.keyframe_points})
worst, moved = 0.0, 0.0
best, best_t = -1.0, times[0]  # the picture's frame: where the face moves most
for t in times:
    scene.frame_set(int(t), subframe=t - int(t))
    depsgraph = bpy.context.evaluated_depsgraph_get()
    ev = face.evaluated_get(depsgraph)
    mesh = ev.to_mesh()
    for e in empties:
        at = e.evaluated_get(depsgraph).matrix_world.translation
        v = ev.matrix_world @ mesh.vertices[e["optimark_vertex"]].co
        worst = max(worst, (at - v).length)
        moved = max(moved, (v - face.matrix_world @ face.data.vertices[e["optimark_vertex"]].co).length)
    motion = sum((mesh.vertices[i].co - face.data.vertices[i].co).length for i in range(len(co)))
    if motion > best:
        best, best_t = motion, t
    ev.to_mesh_clear()
say(f"riding: largest distance from its vertex {worst:.3g} m over {len(times)} keyframes "
      f"(the vertices moved up to {moved * 1000:.2f} mm)")
assert worst < 1e-6, worst
assert moved > 1e-4, moved  # the face did move, so the check is not of a still face

# The picture: the frame where the face moves most, from the front, Cycles on the CPU.
scene.frame_set(int(best_t), subframe=best_t - int(best_t))
skin = bpy.data.materials.new("optimark face")
skin.use_nodes = True
skin.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (0.80, 0.72, 0.66, 1.0)
face.data.materials.append(skin)
for p in face.data.polygons:
    p.use_smooth = True
lo = Vector([min(c[a] for c in co) for a in range(3)])
hi = Vector([max(c[a] for c in co) for a in range(3)])
mid, size = (lo + hi) / 2, max(hi.x - lo.x, hi.z - lo.z)
cam_data = bpy.data.cameras.new("front")
cam_data.type = "ORTHO"
cam_data.ortho_scale = size * 1.15
cam = bpy.data.objects.new("front", cam_data)
scene.collection.objects.link(cam)
cam.location = (mid.x, lo.y - 10 * size, mid.z)  # in front of the face (it looks along -y)
cam.rotation_euler = (1.5707963, 0.0, 0.0)
scene.camera = cam
sun_data = bpy.data.lights.new("sun", "SUN")
sun_data.energy = 2.2
sun = bpy.data.objects.new("sun", sun_data)
sun.rotation_euler = (1.1, 0.0, -0.4)
scene.collection.objects.link(sun)
world = bpy.data.worlds.new("optimark")
world.use_nodes = True
world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.25, 0.25, 0.27, 1.0)
scene.world = world
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = 24
scene.cycles.use_denoising = False
scene.render.resolution_x = scene.render.resolution_y = 560
scene.render.film_transparent = False
scene.render.image_settings.file_format = "PNG"
scene.render.filepath = png
bpy.ops.render.render(write_still=True)
image = bpy.data.images.load(png)
pixels = list(image.pixels)
colours = {tuple(round(v, 1) for v in pixels[i:i + 3]) for i in range(0, len(pixels), 4 * 97)}
say(f"picture: {png}, {image.size[0]} x {image.size[1]}, frame {best_t:.0f}, {len(colours)} distinct colours sampled")
assert image.size[0] == 560 and len(colours) >= 8, len(colours)
print("\n".join(said))
print("BLENDER_LAYOUT_OK")
