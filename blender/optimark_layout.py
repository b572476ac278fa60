# optimark layout: a Blender add-on (File > Import > optimark layout (.json)).
#
# It places the markers of a layout report (`optimark layout --json`) as named empties,
# coloured by region, so that an artist sees on the face where to glue. With a mesh active
# (typically the rig of `optimark rig`, or a take of `optimark drive --rig`, imported with
# File > Import > glTF 2.0), each marker is snapped to the mesh's nearest vertex and parented to
# it, so it rides the face as the take plays.
#
# Coordinates: the layout's positions are mm in the capture's frame. "Y up" (the default) reads
# them as glTF does, which is how optimark's rigs import: Blender's (x, -z, y) / 1000. "Z up"
# takes them as they are.
#
# The colours are the region colours of optimark's SVG and HTML pictures (the i-th region of
# the report's "regions": hue i x 137.5 degrees, lightness 0.45 / 0.60 alternating, saturation
# 0.70; svg/drawing.hpp cluster_colour).
#
# Install: Edit > Preferences > Add-ons > Install..., pick this file, tick "optimark layout".
# Scripts: `import optimark_layout; optimark_layout.import_layout(context, path, ...)`.
# Tested headless by tests/blender (ctest blender.rig).

bl_info = {
    "name": "optimark layout",
    "author": "optimark",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "File > Import > optimark layout (.json)",
    "description": "Place an optimark layout's markers as named empties, coloured by region, on the face",
    "category": "Import-Export",
}

import colorsys
import json
import math
import os

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, StringProperty
from bpy_extras.io_utils import ImportHelper
from mathutils import Matrix, Vector
from mathutils.kdtree import KDTree


class LayoutError(ValueError):
    """A file that is not a layout report, or a marker the report gets wrong; the text names it."""


def region_colour(i):
    """The i-th region's colour, as optimark's pictures draw it (RGBA, 0-1)."""
    h = math.fmod(i * 137.507764, 360.0) / 360.0
    l = 0.45 if i % 2 == 0 else 0.60
    r, g, b = colorsys.hls_to_rgb(h, l, 0.70)
    return (r, g, b, 1.0)


def read_layout(path):
    """The report's markers as [(name, region, (x, y, z) mm)] and its regions in order.
    Raises LayoutError naming what is wrong."""
    try:
        with open(path, encoding="utf-8") as f:
            report = json.load(f)
    except OSError as e:
        raise LayoutError(f"{path}: cannot read it ({e.strerror})") from None
    except (ValueError, UnicodeDecodeError) as e:
        raise LayoutError(f"{path}: not JSON ({e})") from None
    if not isinstance(report, dict) or not isinstance(report.get("layout"), list):
        raise LayoutError(f"{path}: not an optimark layout report (no \"layout\" list; write one with "
                          "`optimark layout --json`)")
    regions = [r.get("name") for r in report.get("regions", []) if isinstance(r, dict)]
    markers, seen = [], set()
    for i, m in enumerate(report["layout"]):
        if not isinstance(m, dict) or not isinstance(m.get("name"), str) or not m["name"]:
            raise LayoutError(f"{path}: layout marker {i} has no name")
        p = m.get("position")
        if (not isinstance(p, list) or len(p) != 3 or
                not all(isinstance(v, (int, float)) and math.isfinite(v) for v in p)):
            raise LayoutError(f"{path}: marker '{m['name']}' has no position [x, y, z] in mm")
        if m["name"] in seen:
            raise LayoutError(f"{path}: marker '{m['name']}' appears twice")
        seen.add(m["name"])
        region = m.get("region") if isinstance(m.get("region"), str) else ""
        if region not in regions:
            regions.append(region)
        markers.append((m["name"], region, tuple(float(v) for v in p)))
    if not markers:
        raise LayoutError(f"{path}: the layout holds no marker")
    return markers, regions


def to_blender(p, up, scale):
    """A capture position (mm) in Blender's frame (m)."""
    x, y, z = (v * scale for v in p)
    return Vector((x, -z, y)) if up == "Y" else Vector((x, y, z))


def _material(name, colour):
    mat = bpy.data.materials.get(name) or bpy.data.materials.new(name)
    mat.diffuse_color = colour  # the viewport's solid colour
    mat.use_nodes = True
    bsdf = mat.node_tree.nodes.get("Principled BSDF")
    if bsdf:
        bsdf.inputs["Base Color"].default_value = colour
    return mat


def _dot_mesh(name, radius, mat):
    """A small sphere (the glued dot) shared by a region's markers."""
    import bmesh
    me = bpy.data.meshes.new(name)
    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=12, v_segments=8, radius=radius)
    bm.to_mesh(me)
    bm.free()
    for poly in me.polygons:
        poly.use_smooth = True
    me.materials.append(mat)
    return me


def import_layout(context, path, up="Y", scale=0.001, mesh=None, snap=True, dot_radius_mm=1.5):
    """Place `path`'s markers (see the top). `mesh`: the face to put them on (a mesh object; None:
    none). Returns the empties, in the report's order. Raises LayoutError."""
    markers, regions = read_layout(path)
    stem = os.path.splitext(os.path.basename(path))[0]
    root = bpy.data.collections.new(f"optimark layout {stem}")
    context.scene.collection.children.link(root)
    colours = {r: region_colour(i) for i, r in enumerate(regions)}
    per_region = {}
    for i, r in enumerate(regions):
        c = bpy.data.collections.new(f"{stem}: {r or 'no region'}")
        c.color_tag = f"COLOR_0{i % 8 + 1}"  # the outliner's tag, as near as its 8 colours go
        root.children.link(c)
        dot = None
        if dot_radius_mm > 0:
            dot = _dot_mesh(f"optimark dot {r}", dot_radius_mm * scale, _material(f"optimark region {r}", colours[r]))
        per_region[r] = (c, dot)
    tree, verts, world = None, None, None
    if mesh is not None:
        if mesh.type != "MESH":
            raise LayoutError(f"'{mesh.name}' is not a mesh")
        world = mesh.matrix_world
        verts = [world @ v.co for v in mesh.data.vertices]
        if not verts:
            raise LayoutError(f"mesh '{mesh.name}' has no vertex")
        tree = KDTree(len(verts))
        for i, v in enumerate(verts):
            tree.insert(v, i)
        tree.balance()
    empties = []
    for name, region, p in markers:
        collection, dot = per_region[region]
        e = bpy.data.objects.new(name, None)
        e.empty_display_type = "SPHERE"
        e.empty_display_size = max(dot_radius_mm, 1.0) * scale * 1.5
        e.color = colours[region]
        e["optimark_region"] = region
        e["optimark_position_mm"] = list(p)
        collection.objects.link(e)
        at = to_blender(p, up, scale)
        if tree is not None:
            _, index, distance = tree.find(at)
            e["optimark_vertex"] = index
            e["optimark_distance_mm"] = distance / scale
            if snap:
                at = verts[index]
            # Parented to its vertex: Blender's parent matrix is then a translation to the
            # vertex's world position (as the face deforms); its inverse at rest keeps the marker
            # where it is placed, and it moves as the vertex does.
            e.parent = mesh
            e.parent_type = "VERTEX"
            e.parent_vertices[0] = index
            e.matrix_parent_inverse = Matrix.Translation(-verts[index])
        e.location = at
        if dot is not None:
            d = bpy.data.objects.new(name + ".dot", dot)
            d.parent = e
            d.color = colours[region]
            d.hide_select = True
            collection.objects.link(d)
        empties.append(e)
    return empties


class ImportOptimarkLayout(bpy.types.Operator, ImportHelper):
    """Place an optimark layout's markers as named empties, coloured by region"""
    bl_idname = "import_scene.optimark_layout"
    bl_label = "Import optimark layout"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".json"
    filter_glob: StringProperty(default="*.json", options={"HIDDEN"})
    up: EnumProperty(name="Up axis", items=[("Y", "Y up (glTF, as optimark's rigs import)", ""),
                                             ("Z", "Z up (as written)", "")], default="Y")
    scale: FloatProperty(name="Scale", description="Blender units per mm of the layout", default=0.001,
                         min=1e-9, soft_max=1.0)
    on_mesh: BoolProperty(name="On the active mesh", default=True,
                          description="Parent each marker to the active mesh's nearest vertex, so it rides the face")
    snap: BoolProperty(name="Snap to the vertex", default=True,
                       description="Place each marker on its nearest vertex (else keep its own position)")
    dot_radius_mm: FloatProperty(name="Dot radius (mm)", default=1.5, min=0.0, soft_max=10.0)

    def execute(self, context):
        active = context.active_object if self.on_mesh else None
        if active is not None and active.type != "MESH":
            active = None
        try:
            empties = import_layout(context, self.filepath, self.up, self.scale, active, self.snap, self.dot_radius_mm)
        except LayoutError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        where = f" on '{active.name}'" if active is not None else ""
        self.report({"INFO"}, f"optimark layout: {len(empties)} markers{where}")
        return {"FINISHED"}


def menu_func(self, context):
    self.layout.operator(ImportOptimarkLayout.bl_idname, text="optimark layout (.json)")


def register():
    bpy.utils.register_class(ImportOptimarkLayout)
    bpy.types.TOPBAR_MT_file_import.append(menu_func)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(menu_func)
    bpy.utils.unregister_class(ImportOptimarkLayout)


if __name__ == "__main__":
    register()
