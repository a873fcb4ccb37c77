"""Learned VJTR (objrecon_vjtr): the crop builder against a per-pixel brute force, output
sampling, network shapes for every pattern and input combination, the .vjtr container, export
to ONNX loaded by OpenCV DNN with PyTorch's outputs, and resumable training."""
import json
import os
import struct

import cv2
import numpy as np
import pytest
import torch

from objrecon_vjtr import crops, data, export, modelfile, train
from objrecon_vjtr.model import PATTERNS, NetConfig, VjtrNet

torch.set_num_threads(2)


def scene(seed=0, h=60, w=80):
    rng = np.random.default_rng(seed)
    color = rng.integers(0, 256, (h, w, 3), dtype=np.uint8)
    depth = (0.8 + 0.2 * rng.random((h, w))).astype(np.float32)
    depth[rng.random((h, w)) < 0.1] = 0  # holes
    mask = np.zeros((h, w), bool)
    mask[10:40, 5:30] = True
    mask[12:20, 5:9] = False
    return color, depth, mask


def brute_crop(color, depth, mask, n):
    ys, xs = np.nonzero(mask)
    u0, v0, u1, v1 = xs.min(), ys.min(), xs.max() + 1, ys.max() + 1
    m = max(u1 - u0, v1 - v0)
    pad = max(2, m // 8)
    s = m + 2 * pad
    cu0, cv0 = int(np.floor((u0 + u1 - s) / 2)), int(np.floor((v0 + v1 - s) / 2))
    h, w = depth.shape
    cells = []
    for i in range(n):
        for j in range(n):
            u = cu0 + ((2 * j + 1) * s) // (2 * n)
            v = cv0 + ((2 * i + 1) * s) // (2 * n)
            ins = 0 <= u < w and 0 <= v < h
            z = float(depth[v, u]) if ins else 0.0
            cells.append((i, j, u, v, ins, ins and bool(mask[v, u]), ins and 0.1 <= z <= 10.0, z))
    zs = sorted(np.float32(c[7]) for c in cells if c[5] and c[6])
    zmed = zs[(len(zs) - 1) // 2]
    x = np.zeros((7, n, n), np.float32)
    for i, j, u, v, ins, mk, valid, z in cells:
        if mk:
            x[0:3, i, j] = color[v, u].astype(np.float32) / np.float32(255)
            x[5, i, j] = 1
            x[6, i, j] = float((u + 2 * v) % 5 == 0)
        if valid:
            x[3, i, j] = np.clip((np.float32(z) - zmed) / np.float32(0.05), -4, 4)
        else:
            x[4, i, j] = 1
    return x, zmed, (cu0, cv0, s)


@pytest.mark.parametrize("n", [32, 64])
def test_crop_matches_brute_force(n):
    color, depth, mask = scene()
    cr = crops.build_crop(color, depth, mask, n)
    x, zmed, geo = brute_crop(color, depth, mask, n)
    assert cr["geometry"] == geo
    assert cr["z_med"] == zmed
    np.testing.assert_array_equal(cr["x"], x)


def test_crop_outside_image_and_no_depth():
    color, depth, mask = scene()
    edge = np.zeros_like(mask)
    edge[0:15, 0:10] = True  # the square reaches past the image corner
    cr = crops.build_crop(color, depth, edge, 32)
    x, zmed, _ = brute_crop(color, depth, edge, 32)
    np.testing.assert_array_equal(cr["x"], x)
    assert cr["x"][4][~cr["inside"]].min() == 1  # outside = hole
    assert crops.build_crop(color, np.zeros_like(depth), mask, 32) is None


def test_sample_output_bilinear():
    n, geo = 8, (10, 20, 16)
    out = np.zeros((1, n, n))
    out[0] = np.arange(n)[None, :] * 2.0 + np.arange(n)[:, None] * 3.0  # affine in the cell
    # pixel u maps to cell x = (u - 10 + 0.5) * 8 / 16 - 0.5; inside the grid the sample is affine
    u, v = np.array([14, 15, 17]), np.array([25, 24, 28])
    x = (u - 10 + 0.5) * 0.5 - 0.5
    y = (v - 20 + 0.5) * 0.5 - 0.5
    np.testing.assert_allclose(crops.sample_output(out, geo, n, u, v)[0], 2 * x + 3 * y, atol=1e-12)
    assert crops.sample_output(out, geo, n, [0], [0])[0, 0] == 0  # clamped to cell (0, 0)


@pytest.mark.parametrize("depth", sorted(PATTERNS))
@pytest.mark.parametrize("combo", sorted(crops.COMBOS))
def test_network_shapes(depth, combo):
    ch = crops.COMBOS[combo]
    net = VjtrNet(NetConfig(depth=depth, width=4, in_channels=len(ch), depth_index=ch.index(3), size=64)).eval()
    x = torch.randn(3, len(ch), 64, 64)
    with torch.no_grad():
        y = net(x)
        r, logit = net.forward_logits(x)
    assert y.shape == (3, 2, 64, 64)
    assert r.shape == logit.shape == (3, 64, 64)
    assert float(y[:, 1].min()) >= 0 and float(y[:, 1].max()) <= 1
    torch.testing.assert_close(y[:, 0], r)


def test_network_config_rejects_bad_values():
    for bad in (NetConfig(depth=20), NetConfig(size=48), NetConfig(in_channels=2, depth_index=2)):
        with pytest.raises(ValueError):
            bad.validate()


def test_modelfile_roundtrip_and_errors(tmp_path):
    meta = {"format": "objrecon-vjtr", "size": 64}
    blob = modelfile.dumps(meta, b"onnx-bytes")
    assert modelfile.loads(blob) == (meta, b"onnx-bytes")
    with pytest.raises(modelfile.ModelFileError, match="not an objrecon"):
        modelfile.loads(b"XXXXXXXX" + blob[8:])
    with pytest.raises(modelfile.ModelFileError, match="truncated"):
        modelfile.loads(blob[:-1])
    with pytest.raises(modelfile.ModelFileError, match="version"):
        modelfile.loads(blob[:8] + struct.pack("<I", 9) + blob[12:])


def test_export_opencv_matches_torch(tmp_path):
    torch.manual_seed(0)
    net = VjtrNet(NetConfig(depth=18, width=4)).eval()
    for m in net.modules():  # non-trivial batch-norm statistics
        if isinstance(m, torch.nn.BatchNorm2d):
            m.running_mean.uniform_(-0.2, 0.2)
            m.running_var.uniform_(0.5, 1.5)
    onx = export.onnx_bytes(net)
    path = tmp_path / "m.onnx"
    path.write_bytes(onx)
    cv = cv2.dnn.readNetFromONNX(str(path))
    x = np.random.default_rng(1).standard_normal((5, 7, 64, 64)).astype(np.float32)
    cv.setInput(x)
    y = cv.forward()
    with torch.no_grad():
        yt = net(torch.from_numpy(x)).numpy()
    assert y.shape == (5, 2, 64, 64)
    np.testing.assert_allclose(y, yt, atol=1e-4)


def make_npz(path, k=6, n=64, seed=0):
    rng = np.random.default_rng(seed)
    x = np.zeros((k, 7, n, n), np.float16)
    x[:, 5] = 1
    x[:, 3] = rng.normal(0, 0.1, (k, n, n))
    t = (x[:, 3].astype(np.float32) * 0.5).astype(np.float32)
    data.save(str(path), {"x": x, "t": t, "tmask": np.ones((k, n, n), bool), "z_med": np.ones(k, np.float32),
                          "cls": np.ones(k, np.int16), "frame": np.arange(k, dtype=np.int32)})


def test_training_resumes(tmp_path):
    npz = tmp_path / "d.npz"
    make_npz(npz)
    out = tmp_path / "run"
    args = ["--train", str(npz), "--val", str(npz), "--out", str(out), "--width", "4", "--batch", "4", "--ckpt-every", "2"]
    train.main(args + ["--iters", "3"])
    assert torch.load(out / "ckpt.pt")["iter"] == 3
    train.main(args + ["--iters", "5"])
    res = json.load(open(out / "val.json"))
    assert res["iter"] == 5 and res["val"]["cells"] == 6 * 64 * 64
    with pytest.raises(SystemExit):
        train.main(args[:-2] + ["--ckpt-every", "2", "--iters", "6", "--depth", "34"])  # other config
    export.main(["--ckpt", str(out / "ckpt.pt"), "--out", str(tmp_path / "m.vjtr")])
    meta, onx = modelfile.loads((tmp_path / "m.vjtr").read_bytes())
    assert meta["channels"] == list(crops.COMBOS["CDM"]) and meta["size"] == 64 and len(onx) > 1000


def test_dataset_targets_from_ground_truth(tmp_path):
    color, depth, mask = scene()
    label = mask.astype(np.int32) * 3
    gt = np.where(mask, np.float32(0.9), np.float32(0)).astype(np.float32)
    owner = label.copy()
    owner[30:40, :] = 0  # ground truth says another surface owns these rows
    (c, cr, t, tm), = data.frame_crops(color, depth, label, gt, owner, 32)
    assert c == 3
    uu, vv = np.meshgrid(cr["us"], cr["vs"])
    inside = cr["inside"]
    expect = inside & mask[np.clip(vv, 0, 59), np.clip(uu, 0, 79)] & ~((vv >= 30) & (vv < 40))
    np.testing.assert_array_equal(tm, expect)
    np.testing.assert_allclose(t[tm], (np.float32(0.9) - cr["z_med"]) / np.float32(0.05), rtol=1e-6)
