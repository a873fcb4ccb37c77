#!/usr/bin/python3
"""Writes the small seed inputs of fuzz/corpus/<target>/ (committed; rerun to regenerate).

Every seed is generated here: tiny valid files of each format and the model containers of
models/ with their real metadata but a 16-byte stand-in graph. scripts/fuzz adds real files from
../shared/data at run time.
"""
import json
import os
import struct
import sys

import cv2
import numpy as np
import scipy.io

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "fuzz", "corpus")


def put(target, name, data):
    d = os.path.join(OUT, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)


def meta():
    K = np.array([[1066.778, 0, 312.9869], [0, 1067.487, 241.3109], [0, 0, 1]])
    R = np.eye(3)
    poses = np.zeros((3, 4, 2))
    for i in range(2):
        poses[:, :3, i] = R
        poses[:, 3, i] = [0.1 * i, 0, 1.0]
    base = {"intrinsic_matrix": K, "factor_depth": np.array([[10000.0]]),
            "cls_indexes": np.array([[1.0], [5.0]]), "poses": poses}
    os.makedirs(OUT, exist_ok=True)
    tmp = os.path.join(OUT, "tmp.mat")
    for name, d, comp in [("two-objects.mat", base, False), ("compressed.mat", base, True),
                          ("one-pose-3x4.mat", dict(base, cls_indexes=np.array([[3.0]]),
                                                    poses=poses[:, :, 0]), False),
                          ("uint8-ids.mat", dict(base, cls_indexes=np.array([[1], [5]], np.uint8)), False)]:
        scipy.io.savemat(tmp, d, do_compression=comp, oned_as="column")
        with open(tmp, "rb") as f:
            put("fuzz_ycbv_meta", name, f.read())
    os.remove(tmp)


def images():
    rng = np.random.default_rng(1)
    color = rng.integers(0, 255, (6, 8, 3), np.uint8)
    depth = rng.integers(0, 65535, (6, 8), np.uint16)
    label = rng.integers(0, 4, (6, 8), np.uint8)
    for name, img, ext in [("color.png", color, ".png"), ("depth16.png", depth, ".png"),
                           ("label8.png", label, ".png"), ("color.jpg", color, ".jpg"),
                           ("color.bmp", color, ".bmp"), ("depth.tif", depth, ".tif"),
                           ("grey.pgm", label, ".pgm"), ("depth.pfm", depth.astype(np.float32), ".pfm")]:
        ok, buf = cv2.imencode(ext, img)
        assert ok, name
        put("fuzz_image", name, buf.tobytes())


def ply():
    head = ("ply\nformat binary_little_endian 1.0\ncomment objrecon\nelement vertex {}\n"
            "property float x\nproperty float y\nproperty float z\nproperty uchar red\n"
            "property uchar green\nproperty uchar blue\nproperty ushort u\nproperty ushort v\n"
            "property ushort instance\nproperty ushort class_id\nend_header\n")
    recs = b"".join(struct.pack("<fffBBBHHHH", 0.1 * i, -0.2, 1.0 + i, 10, 20, 30, i, 2 * i, 1, 5)
                    for i in range(3))
    put("fuzz_ply", "three-points.ply", head.format(3).encode() + recs)
    put("fuzz_ply", "empty.ply", head.format(0))


def obj():
    put("fuzz_obj", "triangle.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    put("fuzz_obj", "quad-uv.obj", "# quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\n"
        "vt 1 1\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1 4/4/1\n")
    put("fuzz_obj", "relative.obj", "v 0 0 0 1\nv 1 0 0\nv 0 1 0\nv 1 1 1\nf -4//1 -3//1 -2//1\nf -1 -2 -3 # c\n")


def intrinsics():
    put("fuzz_intrinsics", "open3d.json", json.dumps(
        {"width": 640, "height": 480,
         "intrinsic_matrix": [525.0, 0.0, 0.0, 0.0, 525.0, 0.0, 319.5, 239.5, 1.0]}, indent=1))
    put("fuzz_intrinsics", "text.txt", "517.3 516.5 318.6 255.3\n")
    put("fuzz_intrinsics", "text-skew.txt", "517.3 516.5 318.6 255.3 0.5\n")


def tum():
    rgb = "# color images\n# timestamp filename\n1305031102.175304 rgb/1305031102.175304.png\n" \
          "1305031102.211214 rgb/1305031102.211214.png\n"
    depth = "# depth maps\n1305031102.160407 depth/1305031102.160407.png\n" \
            "1305031102.226738 depth/1305031102.226738.png\n"
    put("fuzz_tum_lists", "two-frames.txt", rgb + "\0" + depth)


def models():
    # .vjtr: magic | u32 1 | u32 J | JSON | u64 A | ONNX
    with open(os.path.join(ROOT, "models", "vjtr-ycbv-r18.vjtr"), "rb") as f:
        b = f.read(1 << 20)
    j = struct.unpack_from("<I", b, 12)[0]
    meta_json = b[16:16 + j]
    graph = b"\x08\x07\x12\x07pytorch" [:16].ljust(16, b"\0")
    put("fuzz_vjtr_model", "shipped-meta.vjtr",
        b[:8] + struct.pack("<II", 1, len(meta_json)) + meta_json + struct.pack("<Q", 16) + graph)
    # .yolact: magic | u32 1 | u32 J | JSON | u64 A | main | u64 B | mask-IoU
    with open(os.path.join(ROOT, "models", "yolact-ycbv-r18l.yolact"), "rb") as f:
        b = f.read(1 << 20)
    j = struct.unpack_from("<I", b, 12)[0]
    meta_json = b[16:16 + j]
    put("fuzz_yolact_model", "shipped-meta.yolact",
        b[:8] + struct.pack("<II", 1, len(meta_json)) + meta_json + struct.pack("<Q", 16) + graph
        + struct.pack("<Q", 16) + graph)


if __name__ == "__main__":
    meta()
    images()
    ply()
    obj()
    intrinsics()
    tum()
    models()
    sys.exit(0)
