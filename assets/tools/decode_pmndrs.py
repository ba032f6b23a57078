"""Makes assets/models/suzanne.glb and bunny.glb from npm @pmndrs/assets
1.7.0 (CC0).

The package ships models/suzi.glb.js and models/bunny.glb.js: each a base64
data URI of a GLB whose one primitive is Draco-compressed
(KHR_draco_mesh_compression). This decodes one once with DracoPy and writes
a plain GLB (positions, normals, u32 indices, one opaque single-sided
material: base colour 0.8, metallic 0, roughness 0.5), so the renderer
needs no Draco decoder.

    npm pack @pmndrs/assets@1.7.0 && tar xzf pmndrs-assets-1.7.0.tgz
    pip install DracoPy numpy
    python3 assets/tools/decode_pmndrs.py package/models/suzi.glb.js assets/models/suzanne.glb suzanne suzi.glb
    python3 assets/tools/decode_pmndrs.py package/models/bunny.glb.js assets/models/bunny.glb bunny bunny.glb
"""
import base64
import json
import struct
import sys

import DracoPy
import numpy as np


def main(src, dst, name, source_name):
    text = open(src).read()
    glb = base64.b64decode(text.split("base64,", 1)[1].rsplit("'", 1)[0])
    magic, _version, _length = struct.unpack("<III", glb[:12])
    assert magic == 0x46546C67
    json_len, _ = struct.unpack("<II", glb[12:20])
    doc = json.loads(glb[20:20 + json_len])
    off = 20 + json_len
    bin_len, _ = struct.unpack("<II", glb[off:off + 8])
    binary = glb[off + 8:off + 8 + bin_len]
    prim = doc["meshes"][0]["primitives"][0]
    view = doc["bufferViews"][prim["extensions"]["KHR_draco_mesh_compression"]["bufferView"]]
    start = view.get("byteOffset", 0)
    mesh = DracoPy.decode(binary[start:start + view["byteLength"]])
    pos = np.asarray(mesh.points, dtype=np.float32).reshape(-1, 3)
    nrm = np.asarray(mesh.normals, dtype=np.float32).reshape(-1, 3)
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    idx = np.asarray(mesh.faces, dtype=np.uint32).reshape(-1)
    blobs = [idx.tobytes(), pos.tobytes(), nrm.tobytes()]
    views, offset = [], 0
    for b in blobs:
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(b)})
        offset += (len(b) + 3) // 4 * 4
    body = b"".join(b + b"\0" * ((-len(b)) % 4) for b in blobs)
    out = {
        "asset": {"version": "2.0", "generator": f"closedlight assets/tools/decode_pmndrs.py (from @pmndrs/assets {source_name}, CC0)"},
        "buffers": [{"byteLength": len(body)}],
        "bufferViews": views,
        "accessors": [
            {"bufferView": 0, "componentType": 5125, "count": int(idx.size), "type": "SCALAR"},
            {"bufferView": 1, "componentType": 5126, "count": int(len(pos)), "type": "VEC3",
             "min": pos.min(axis=0).tolist(), "max": pos.max(axis=0).tolist()},
            {"bufferView": 2, "componentType": 5126, "count": int(len(nrm)), "type": "VEC3"},
        ],
        "materials": [{"name": "base", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.5}}],
        "meshes": [{"name": name, "primitives": [{"attributes": {"POSITION": 1, "NORMAL": 2}, "indices": 0, "material": 0, "mode": 4}]}],
        "nodes": [{"name": name, "mesh": 0}],
        "scenes": [{"name": "Scene", "nodes": [0]}],
        "scene": 0,
    }
    js = json.dumps(out, separators=(",", ":")).encode()
    js += b" " * ((-len(js)) % 4)
    total = 12 + 8 + len(js) + 8 + len(body)
    with open(dst, "wb") as f:
        f.write(struct.pack("<III", 0x46546C67, 2, total))
        f.write(struct.pack("<II", len(js), 0x4E4F534A) + js)
        f.write(struct.pack("<II", len(body), 0x004E4942) + body)
    print(f"{dst}: {len(pos)} vertices, {idx.size // 3} triangles, bounds {pos.min(axis=0)} .. {pos.max(axis=0)}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4])
