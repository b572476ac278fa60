"""Run inside Blender (blender -b --factory-startup --python check_rig.py -- RIG TAKE FRAMES_DIR K):
Blender's own glTF importer reads optimark's rig and take. Prints one line per check and
"BLENDER_RIG_OK" at the end; an AssertionError (exit code 1 with --python-exit-code 1) otherwise.

- The rig imports as one mesh with 3K + 1 shape keys: the basis, then <marker>.x|y|z.
- The take imports with an action over its frames (one keyframe per exported frame).
- At every keyframe the evaluated mesh equals optimark's driven positions (the OBJ sequence of
  `drive --rig ... --out frames/take.obj`, mm, glTF's y up) within 1e-5 m, once each key's
  slider range is widened: Blender's importer leaves it at 0..1, which clamps a negative
  displacement (and one above 1 mm) - the limit a user must lift too (-10..10 is Blender's most).
"""
import os
import sys

import numpy
numpy.bool = bool  # Debian 12's Blender 3.4 importer uses numpy.bool, which numpy 1.24 removed

import bpy  # noqa: E402

rig, take, frames, k = sys.argv[sys.argv.index("--") + 1:]
k = int(k)


def load(path):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=path)
    meshes = [o for o in bpy.context.scene.objects if o.type == 'MESH']
    assert len(meshes) == 1, f"{path}: {len(meshes)} meshes"
    return meshes[0]


o = load(rig)
keys = o.data.shape_keys.key_blocks
assert len(keys) == 3 * k + 1, f"rig: {len(keys)} shape keys, expected {3 * k + 1}"
names = [kb.name for kb in keys]
assert all(n.rsplit(".", 1)[1] in "xyz" for n in names[1:]), names[:7]
assert names[1][:-2] == names[2][:-2] == names[3][:-2], names[:4]
print(f"rig: {len(keys)} shape keys, {names[1]} ... {names[-1]}")

o = load(take)
keys = o.data.shape_keys.key_blocks
for kb in keys[1:]:
    kb.slider_min, kb.slider_max = -10.0, 10.0
action = o.data.shape_keys.animation_data.action
times = sorted({p.co[0] for c in action.fcurves for p in c.keyframe_points})
obj = sorted(f for f in os.listdir(frames) if f.endswith(".obj"))
assert len(times) == len(obj) >= 3, f"take: {len(times)} keyframes, {len(obj)} OBJ frames"
print(f"take: action '{action.name}' over {len(times)} keyframes, {action.frame_range[0]:.2f} to {action.frame_range[1]:.2f}")
scene = bpy.context.scene
worst = 0.0
for i, t in enumerate(times):
    scene.frame_set(int(t), subframe=t - int(t))
    ev = o.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = ev.to_mesh()
    want = [tuple(float(v) / 1000 for v in line.split()[1:4])
            for line in open(os.path.join(frames, obj[i])) if line.startswith("v ")]
    assert len(want) == len(mesh.vertices), (len(want), len(mesh.vertices))
    for v, (x, y, z) in zip(mesh.vertices, want):  # glTF y up -> Blender z up: (x, -z, y)
        worst = max(worst, abs(v.co[0] - x), abs(v.co[1] + z), abs(v.co[2] - y))
    ev.to_mesh_clear()
print(f"take: largest difference from optimark's driven positions {worst:.3g} m over {len(times)} frames")
assert worst < 1e-5, worst
print("BLENDER_RIG_OK")
