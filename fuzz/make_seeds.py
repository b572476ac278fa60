#!/usr/bin/env python3
"""Writes the small hand-made seed inputs under fuzz/seeds/ (text formats with no real sample in
../shared/data, and a complete small Maya scene: the real .ma files are 2-4 MB and are cut at
-max_len). Deterministic; rerun after editing. The C3D seeds come from make_c3d_seeds.cpp."""
import base64
import json
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def put(target, name, text):
    d = os.path.join(HERE, "seeds", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "w", newline="") as f:
        f.write(text)


def traj(m, t):
    return (10.0 * m + math.sin(0.3 * t + m), 5.0 * m + math.cos(0.2 * t), 100.0 + 0.5 * t * (m % 3))


# ---- TRC -------------------------------------------------------------------------------
def trc(names, frames, units="mm", sep="\t", gaps=(), axis_line=True, num_frames=None, rate=60):
    out = ["PathFileType\t4\t(X/Y/Z)\tseed.trc"]
    out.append(sep.join(["DataRate", "CameraRate", "NumFrames", "NumMarkers", "Units",
                         "OrigDataRate", "OrigDataStartFrame", "OrigNumFrames"]))
    nf = frames if num_frames is None else num_frames
    out.append(sep.join(str(v) for v in [rate, rate, nf, len(names), units, rate, 1, nf]))
    out.append("Frame#\tTime\t" + "\t\t\t".join(names) + "\t\t")
    if axis_line:
        out.append("\t\t" + "\t".join(f"X{i}\tY{i}\tZ{i}" for i in range(1, len(names) + 1)))
    out.append("")
    for t in range(frames):
        cells = [str(t + 1), f"{t / rate:.5f}"]
        for m in range(len(names)):
            if (t, m) in gaps:
                cells += ["", "", ""]
            else:
                cells += [f"{v:.6f}" for v in traj(m, t)]
        out.append("\t".join(cells))
    return "\n".join(out) + "\n"


put("trc", "basic.trc", trc(["Nose", "Chin", "Brow_L"], 6))
put("trc", "gaps_cm.trc", trc(["A", "B"], 5, units="cm", gaps={(1, 0), (3, 1)}))
put("trc", "no_axis_line_m.trc", trc(["M1"], 3, units="m", axis_line=False))
put("trc", "crlf.trc", trc(["P", "Q"], 4).replace("\n", "\r\n"))
put("trc", "spaces.trc",
    "PathFileType 4 (X/Y/Z) s.trc\nDataRate CameraRate NumFrames NumMarkers Units\n"
    "100 100 2 1 mm\nFrame# Time K\nX1 Y1 Z1\n1 0 1.5 2.5 3.5\n2 0.01 NaN NaN NaN\n")

# ---- wide CSV --------------------------------------------------------------------------
def csv(names, frames, sep=",", suffix="_", time=True, frame=True, gaps=(), quote=False):
    head = (["frame"] if frame else []) + (["time"] if time else [])
    for n in names:
        for a in "xyz":
            cell = f"{n}{suffix}{a}"
            head.append(f'"{cell}"' if quote else cell)
    rows = [sep.join(head)]
    for t in range(frames):
        cells = ([str(t)] if frame else []) + ([f"{t / 60:.6f}"] if time else [])
        for m in range(len(names)):
            cells += ["" if (t, m) in gaps else f"{v:.4f}" for v in traj(m, t)]
        rows.append(sep.join(cells))
    return "\n".join(rows) + "\n"


put("csv", "basic.csv", csv(["nose", "chin", "jaw_L"], 6))
put("csv", "semicolon_gaps.csv", csv(["a", "b"], 5, sep=";", gaps={(2, 1)}))
put("csv", "tab_dot_suffix.csv", csv(["m1", "m2"], 4, sep="\t", suffix=".", time=False))
put("csv", "quoted_no_frame.csv", csv(["lip, upper", "x"], 3, quote=True, frame=False))
put("csv", "nan_na_bom.csv", "\ufeffTime,A_X,A_Y,A_Z,B:x,B:y,B:z,extra\n0,1,2,3,NaN,NA,,7\n0.5,1e3,-2.5,+3,4,5,6,8\n")

# ---- Maya ASCII ------------------------------------------------------------------------
def maya(markers, keys, linear="centimeter", time="film", step=0.4, parent=False, missing=()):
    out = ["//Maya ASCII 2017ff05 scene", "//Name: seed.ma",
           f"currentUnit -l {linear} -a degree -t {time};"]
    if parent:
        out += ['createNode transform -n "head";', '\tsetAttr ".t" -type "double3" 1 2 3 ;']
    for m in markers:
        out.append(f'createNode transform -n "{m}"' + (' -p "head"' if parent else "") + ";")
        out.append(f'\tsetAttr ".t" -type "double3" 0 0 {len(m)} ;')
    for m in markers:
        for ax in "XYZ":
            out.append(f'createNode animCurveTL -n "{m}_translate{ax}";')
            ks = [k for k in range(keys) if (m, ax, k) not in missing]
            out.append(f'\tsetAttr -s {len(ks)} ".ktv[0:{len(ks) - 1}]" ' +
                       " ".join(f"{k * step:g} {0.1 * k + ord(ax) % 7:g}" for k in ks) + " ;")
    for m in markers:
        for ax in "xyz":
            out.append(f'connectAttr "{m}_translate{ax.upper()}.o" "{m}.t{ax}";')
    out.append("// End of seed.ma")
    return "\n".join(out) + "\n"


put("maya_ascii", "basic.ma", maya(["Nose", "Chin"], 5))
put("maya_ascii", "parent_mm_ntsc.ma", maya(["Brow_L", "Brow_R", "Lip"], 4, linear="mm", time="ntsc",
                                            step=1, parent=True))
put("maya_ascii", "missing_key_60fps.ma", maya(["A"], 6, linear="m", time="60fps", step=1,
                                               missing={("A", "Y", 2)}))

# ---- regions JSON ----------------------------------------------------------------------
put("regions_json", "basic.json", '{"regions": {"nose": ["nose"], "jaw": ["jaw_L", "jaw_R"]}}\n')
put("regions_json", "all.json", '{"regions": {"all": ["a", "b", "c", "d", "brow"]}}\n')
put("regions_json", "unicode_escapes.json",
    '{"regions": {"r\\u00e9gion": ["a", "b\\n"], "\\ud83d\\ude00": ["c"]}, "extra": [1, 2.5e3, null, true]}\n')
put("regions_json", "unknown_marker.json", '{"regions": {"x": ["missing", "a"], "y": []}}\n')

# ---- OBJ -------------------------------------------------------------------------------
put("obj", "quad.obj", "# a quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")
put("obj", "forms.obj",
    "o thing\nv 0 0 0 1\nv 1 0 0 0.5 0.5 0.5\nv 0 1 0\nv 1 1 1\nvt 0 0\nvt 1\nvt 0 1 0\n"
    "vn 0 0 1\ng a\ns off\nf 1/1 2/2 3/3\nf 2//1 4//1 3//1\nf -4/-3/-1 -3/-2/-1 -2/-1/-1\n"
    "usemtl m\nl 1 2\np 3\n")
put("obj", "continuation.obj", "v 0 0 \\\n 0\nv 1 0 0\r\nv 0 1 0 # comment\nf 1 2 \\\n3\n")
# ---- glTF ------------------------------------------------------------------------------
def gltf(prims, nodes, scenes=None, animation_times=None):
    """prims: list of dicts {attr: (kind, values, per_element, fmt)} + 'indices'/'mode'/'targets'.
    Returns (json dict, binary blob); buffer 0 is the blob."""
    blob = bytearray()
    views, accessors = [], []

    def add(values, fmt, ctype, typ, stride=0):
        while len(blob) % 4:
            blob.append(0)
        at = len(blob)
        for v in values:
            blob.extend(struct.pack("<" + fmt, v))
        view = {"buffer": 0, "byteOffset": at, "byteLength": len(blob) - at}
        if stride:
            view["byteStride"] = stride
        views.append(view)
        n = {"SCALAR": 1, "VEC2": 2, "VEC3": 3}[typ]
        accessors.append({"bufferView": len(views) - 1, "componentType": ctype,
                          "count": len(values) // n, "type": typ})
        return len(accessors) - 1

    meshes = [{"primitives": []}]
    for pr in prims:
        out = {"attributes": {}}
        for name in ("POSITION", "NORMAL", "TEXCOORD_0"):
            if name in pr:
                typ = "VEC2" if name == "TEXCOORD_0" else "VEC3"
                out["attributes"][name] = add(pr[name], "f", 5126, typ)
        if "indices" in pr:
            fmt, ctype = pr.get("index_type", ("H", 5123))
            out["indices"] = add(pr["indices"], fmt, ctype, "SCALAR")
        if "mode" in pr:
            out["mode"] = pr["mode"]
        if "targets" in pr:
            out["targets"] = [{"POSITION": add(t, "f", 5126, "VEC3")} for t in pr["targets"]]
        meshes[0]["primitives"].append(out)
    doc = {"asset": {"version": "2.0", "generator": "optimark fuzz seeds"}, "meshes": meshes,
           "nodes": nodes, "scenes": scenes or [{"nodes": [0]}], "scene": 0}
    if animation_times:
        t = add(animation_times, "f", 5126, "SCALAR")
        w = add([1.0] * len(animation_times), "f", 5126, "SCALAR")
        doc["animations"] = [{"samplers": [{"input": t, "output": w}],
                              "channels": [{"sampler": 0, "target": {"node": 0, "path": "weights"}}]}]
    doc["bufferViews"], doc["accessors"] = views, accessors
    doc["buffers"] = [{"byteLength": len(blob)}]
    return doc, bytes(blob)


def gltf_text(doc, blob):
    doc = json.loads(json.dumps(doc))
    doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
    return json.dumps(doc, sort_keys=True, indent=1) + "\n"


def glb(doc, blob):
    j = json.dumps(doc, sort_keys=True).encode()
    j += b" " * (-len(j) % 4)
    b = blob + b"\0" * (-len(blob) % 4)
    body = struct.pack("<II", len(j), 0x4E4F534A) + j + struct.pack("<II", len(b), 0x004E4942) + b
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body


def put_bytes(target, name, data):
    d = os.path.join(HERE, "seeds", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


quad = [0, 0, 0, 0.1, 0, 0, 0.1, 0.1, 0, 0, 0.1, 0]
doc, blob = gltf([{"POSITION": quad, "NORMAL": [0, 0, 1] * 4, "TEXCOORD_0": [0, 0, 1, 0, 1, 1, 0, 1],
                   "indices": [0, 1, 2, 0, 2, 3], "targets": [[0, 0, 0.01] * 4]}],
                 [{"mesh": 0, "translation": [0, 1.6, 0], "rotation": [0, 0.7071068, 0, 0.7071068],
                   "scale": [1, 1, 1]}], animation_times=[0.0, 1 / 60])
put("gltf", "quad_trs_target.gltf", gltf_text(doc, blob))
put_bytes("gltf", "quad_trs_target.glb", glb(doc, blob))
doc, blob = gltf([{"POSITION": quad[:9], "indices": [0, 1, 2], "index_type": ("B", 5121)},
                  {"POSITION": quad, "mode": 0}],
                 [{"children": [1], "matrix": [2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0.5, 0, 0, 1]},
                  {"mesh": 0}])
put("gltf", "two_primitives_matrix.gltf", gltf_text(doc, blob))
put_bytes("gltf", "two_primitives_matrix.glb", glb(doc, blob))
doc, blob = gltf([{"POSITION": quad, "indices": [0, 1, 2, 2, 3, 0], "index_type": ("I", 5125)}],
                 [{"mesh": 0}])
doc["bufferViews"][0]["byteStride"] = 12
put("gltf", "uint_indices_stride.gltf", gltf_text(doc, blob))

print("seeds written")
