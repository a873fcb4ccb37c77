"""Writes the C++-vs-PyTorch parity fixture of learned VJTR (tests/vjtr_dnn/test_parity.cpp):
the crops of one real frame (Python crop builder) and the PyTorch output of the checkpoint the
shipped model was exported from, sampled at fixed cells.

  python3 -m objrecon_vjtr.parity_fixture --ckpt DIR/ckpt.pt --model models/X.vjtr
        --scene ../shared/data/ycbv/0002 --frame 000000 --out tests/vjtr_dnn/data/parity.json
"""
import argparse
import json
import os

import cv2
import numpy as np
import scipy.io
import torch

from . import crops, data, export

SAMPLES = 200


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--ckpt", required=True)
    ap.add_argument("--model", required=True, help="the .vjtr exported from --ckpt (its hash is recorded)")
    ap.add_argument("--scene", required=True)
    ap.add_argument("--frame", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    net, ck = export.load_net(a.ckpt)
    n = net.cfg.size
    color = cv2.imread(os.path.join(a.scene, a.frame + "-color.png"), cv2.IMREAD_COLOR)[:, :, ::-1].copy()
    factor = float(np.asarray(scipy.io.loadmat(os.path.join(a.scene, a.frame + "-meta.mat"))["factor_depth"]).ravel()[0])
    depth = data.read_depth(os.path.join(a.scene, a.frame + "-depth.png"), factor)
    label = cv2.imread(os.path.join(a.scene, a.frame + "-label.png"), cv2.IMREAD_UNCHANGED).astype(np.int32)
    rng = np.random.default_rng(7)
    objs = []
    ch = list(crops.COMBOS[ck["combo"]])
    for c in np.unique(label):
        if c == 0 or (label == c).sum() < data.MIN_AREA:
            continue
        cr = crops.build_crop(color, depth, label == c, n)
        if cr is None:
            continue
        with torch.no_grad():
            y = net(torch.from_numpy(cr["x"][ch][None]))[0].numpy()
        cells = rng.integers(0, n * n, SAMPLES)
        objs.append({"class_id": int(c), "u0": int(cr["geometry"][0]), "v0": int(cr["geometry"][1]),
                     "side": int(cr["geometry"][2]), "z_med": float(cr["z_med"]),
                     "channel_sums": [float(s) for s in cr["x"].astype(np.float64).sum(axis=(1, 2))],
                     "cells": [int(q) for q in cells],
                     "depth_rel": [float(v) for v in y[0].ravel()[cells]],
                     "confidence": [float(v) for v in y[1].ravel()[cells]]})
    blob = open(a.model, "rb").read()
    h = 0xcbf29ce484222325
    for byte in blob:  # FNV-1a 64 of the model file: the C++ test checks it is this model
        h = ((h ^ byte) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    with open(a.out, "w") as f:
        json.dump({"model_fnv1a64": f"{h:016x}", "model_bytes": len(blob), "scene": os.path.basename(os.path.normpath(a.scene)), "frame": a.frame,
                   "size": n, "objects": objs}, f, indent=0)
    print(f"wrote {a.out}: {len(objs)} objects")


if __name__ == "__main__":
    main()
