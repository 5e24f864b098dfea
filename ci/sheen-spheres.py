#!/usr/bin/env python3
"""Writes SheenSpheres, a glTF of eight spheres with KHR_materials_sheen, for
comparing the sheen with the Khronos glTF Sample Renderer:

    python3 ci/sheen-spheres.py /tmp/sheen-models
    ROOTS=/tmp/sheen-models ONLY=SheenSpheres VIEWER=... \
        bash ../shared/khronos-reference/run_all.sh

Columns: sheen roughness 0.1, 0.35, 0.65, 1; rows: a white sheen and a red
one; every base a rough dark-blue dielectric (roughness 0.7), so that the
sheen's share of the picture is large. No file of the conformance set has
KHR_materials_sheen.
"""
import base64
import json
import math
import os
import struct
import sys


def sphere(rings=24, segments=48):
    pos, nrm, idx = [], [], []
    for i in range(rings + 1):
        theta = math.pi * i / rings
        for j in range(segments + 1):
            phi = 2 * math.pi * j / segments
            n = (math.sin(theta) * math.cos(phi), math.cos(theta), math.sin(theta) * math.sin(phi))
            pos.append(n)
            nrm.append(n)
    for i in range(rings):
        for j in range(segments):
            a = i * (segments + 1) + j
            b = a + segments + 1
            idx += [a, a + 1, b, b, a + 1, b + 1]
    return pos, nrm, idx


def main(root):
    pos, nrm, idx = sphere()
    blob = b"".join(struct.pack("<3f", *p) for p in pos)
    nrm_at = len(blob)
    blob += b"".join(struct.pack("<3f", *n) for n in nrm)
    idx_at = len(blob)
    blob += b"".join(struct.pack("<I", i) for i in idx)
    roughness = [0.1, 0.35, 0.65, 1.0]
    colors = [[1.0, 1.0, 1.0], [1.0, 0.15, 0.1]]
    materials, nodes = [], []
    for row, color in enumerate(colors):
        for col, r in enumerate(roughness):
            materials.append({
                "name": f"sheen {color} roughness {r}",
                "pbrMetallicRoughness": {
                    "baseColorFactor": [0.02, 0.03, 0.12, 1.0],
                    "metallicFactor": 0.0,
                    "roughnessFactor": 0.7,
                },
                "extensions": {"KHR_materials_sheen": {
                    "sheenColorFactor": color, "sheenRoughnessFactor": r}},
            })
            nodes.append({"mesh": len(materials) - 1,
                          "translation": [2.5 * (col - 1.5), 1.25 - 2.5 * row, 0.0]})
    lo = [min(p[k] for p in pos) for k in range(3)]
    hi = [max(p[k] for p in pos) for k in range(3)]
    gltf = {
        "asset": {"version": "2.0", "generator": "lanterna ci/sheen-spheres.py"},
        "extensionsUsed": ["KHR_materials_sheen"],
        "scene": 0,
        "scenes": [{"nodes": list(range(len(nodes)))}],
        "nodes": nodes,
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2,
                                    "material": m}]} for m in range(len(materials))],
        "materials": materials,
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": nrm_at, "target": 34962},
            {"buffer": 0, "byteOffset": nrm_at, "byteLength": idx_at - nrm_at, "target": 34962},
            {"buffer": 0, "byteOffset": idx_at, "byteLength": len(blob) - idx_at, "target": 34963},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": len(pos), "type": "VEC3", "min": lo, "max": hi},
            {"bufferView": 1, "componentType": 5126, "count": len(nrm), "type": "VEC3"},
            {"bufferView": 2, "componentType": 5125, "count": len(idx), "type": "SCALAR"},
        ],
    }
    out = os.path.join(root, "SheenSpheres", "glTF")
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "SheenSpheres.gltf"), "w") as f:
        json.dump(gltf, f)
    print(os.path.join(out, "SheenSpheres.gltf"))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "/tmp/sheen-models")
