#!/usr/bin/env python3
"""Parity fixture for the C++ YOLACT++ inference (docs/yolact.md, section "Parity fixture").

    /usr/bin/python3 training/make_parity_fixture.py --out DIR [--seed 0]

A light-config model (input 256x256, 22 classes) with random weights: every conv and BN random,
DCN offsets of several pixels (out-of-image samples included) and random modulation, BN
statistics calibrated on the fixture image so that activations stay O(1), the head scaled so
that a few dozen priors pass the confidence threshold and several detections of several
classes survive Fast NMS.  A deterministic synthetic 160x120 RGB frame is made from the seed.
Weights are redrawn (deterministically) until every discrete decision of the post-processing
has a margin (see parity.json "margins"), so float32 differences cannot flip it.

Writes (little-endian float32, row-major): model.yolact, image.png, input.f32, priors.f32,
raw_loc.f32, raw_conf.f32, raw_mask.f32, raw_proto.f32, maskiou_in.f32, maskiou_out.f32,
dcn_s{1,2}_{x,om,w,b,y}.f32, detections.json, masks.u8, parity.json.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
if HERE not in sys.path:
    sys.path.insert(0, HERE)

import numpy as np  # noqa: E402
import torch  # noqa: E402
import torch.nn as nn  # noqa: E402
import torchvision  # noqa: E402

from objrecon_yolact import export, modelfile  # noqa: E402
from objrecon_yolact.config import get_config  # noqa: E402
from objrecon_yolact.dcn import DCN  # noqa: E402
from objrecon_yolact.model import Yolact  # noqa: E402
from objrecon_yolact.postprocess import (decode, detect, fast_nms, final_instances,  # noqa: E402
                                         jaccard, postprocess, preprocess)

INPUT = 256          # smallest square size whose 64x64 prototypes fit the mask-IoU net
FRAME_W, FRAME_H = 160, 120
TARGET_CANDIDATES = 60


def make_image(seed: int) -> np.ndarray:
    """Smooth colour gradients, a few filled shapes and mild noise (uint8 RGB, 120x160)."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:FRAME_H, 0:FRAME_W].astype(np.float64)
    img = np.zeros((FRAME_H, FRAME_W, 3))
    for c in range(3):
        a, b, p = rng.uniform(-1, 1, 3)
        img[..., c] = 128 + 60 * np.sin(a * xx / 25 + b * yy / 20 + p * 3)
    for _ in range(6):
        col = rng.uniform(0, 255, 3)
        cx, cy = rng.uniform(10, FRAME_W - 10), rng.uniform(10, FRAME_H - 10)
        rx, ry = rng.uniform(8, 35), rng.uniform(8, 30)
        if rng.uniform() < 0.5:
            m = ((xx - cx) / rx) ** 2 + ((yy - cy) / ry) ** 2 <= 1
        else:
            m = (np.abs(xx - cx) <= rx) & (np.abs(yy - cy) <= ry)
        img[m] = col
    img += rng.normal(0, 6, img.shape)
    return np.clip(np.round(img), 0, 255).astype(np.uint8)


def randomize(net: Yolact, g: torch.Generator, x: torch.Tensor):
    """Random weights, BN statistics from x, DCN offsets of several pixels."""
    for name, m in net.named_modules():
        if isinstance(m, (nn.Conv2d, DCN)):
            w = m.weight
            fan_in = w.shape[1] * w.shape[2] * w.shape[3]
            with torch.no_grad():
                w.copy_(torch.randn(w.shape, generator=g) * math.sqrt(2.0 / fan_in))
                if m.bias is not None:
                    m.bias.copy_(torch.randn(m.bias.shape, generator=g) * 0.1)
        elif isinstance(m, nn.BatchNorm2d):
            with torch.no_grad():
                m.weight.copy_(torch.rand(m.weight.shape, generator=g) + 0.5)
                m.bias.copy_(torch.randn(m.bias.shape, generator=g) * 0.2)
    for m in net.modules():
        if isinstance(m, DCN):
            om = m.conv_offset_mask
            kk = m.kernel_size ** 2
            fan_in = om.weight.shape[1] * 9
            with torch.no_grad():
                om.weight.copy_(torch.randn(om.weight.shape, generator=g) * (1.0 / math.sqrt(fan_in)))
                b = torch.randn(om.bias.shape, generator=g)
                b[: 2 * kk] *= 2.5          # offsets: several pixels
                om.bias.copy_(b)
    # BN statistics of this very input (cumulative average over one batch = batch stats)
    for m in net.modules():
        if isinstance(m, nn.BatchNorm2d):
            m.reset_running_stats()
            m.momentum = None
    net.train()
    with torch.no_grad():
        net(x)
    for m in net.modules():
        if isinstance(m, nn.BatchNorm2d):
            m.momentum = 0.1
    net.eval()


def _scale_layer(layer: nn.Conv2d, cur_std: float, target: float):
    with torch.no_grad():
        s = target / max(cur_std, 1e-6)
        layer.weight.mul_(s)
        layer.bias.mul_(s)


def calibrate_heads(net: Yolact, x: torch.Tensor, g: torch.Generator):
    """Scale the last layers so that loc ~ N(0, 1), mask pre-tanh std 1.5, logits std 2.5,
    prototypes' P C^T std ~ 4; positive mask-IoU outputs; background bias for ~60 candidates."""
    head = net.prediction_layers[0]
    feats = {}

    def hook(name):
        def f(m, i, o):
            feats.setdefault(name, []).append(o.detach())
        return f

    hs = [head.bbox_layer.register_forward_hook(hook("loc")),
          head.mask_layer.register_forward_hook(hook("mask")),
          head.conf_layer.register_forward_hook(hook("conf")),
          net.proto_net[10].register_forward_hook(hook("proto"))]
    with torch.no_grad():
        net(x)
    for h in hs:
        h.remove()
    cat = {k: torch.cat([t.flatten() for t in v]) for k, v in feats.items()}
    _scale_layer(head.bbox_layer, float(cat["loc"].std()), 1.0)
    _scale_layer(head.mask_layer, float(cat["mask"].std()), 1.5)
    _scale_layer(head.conf_layer, float(cat["conf"].std()), 2.5)
    _scale_layer(net.proto_net[10], float(cat["proto"].abs().mean()), 0.5)
    with torch.no_grad():
        # strictly positive predicted IoUs (no ReLU ties at 0)
        last = net.maskiou_net.maskiou_net[10]
        last.weight.mul_(0.02)
        last.bias.copy_(torch.rand(last.bias.shape, generator=g) * 0.6 + 0.3)
    # background bias: the shift of logit 0 (on the logits of the pass above, which scale
    # with the conf layer) that gives 30..120 candidates with the widest margin to conf_thresh
    C = net.cfg.num_classes
    sc = 2.5 / max(float(cat["conf"].std()), 1e-6)
    lg = torch.cat([t.permute(0, 2, 3, 1).reshape(-1, C) for t in feats["conf"]], 0) * sc
    # best foreground probability as a function of the shift t, for all t at once:
    # p(t) = exp(max fg) / (exp(l0 + t) + sum fg exp), in float64
    l = lg.double()
    ref = l.max(1, keepdim=True).values
    e = torch.exp(l - ref)
    a0, bsum, mfg = e[:, 0], e[:, 1:].sum(1), e[:, 1:].max(1).values
    shifts = torch.linspace(-5.0, 25.0, 601, dtype=torch.float64)
    p = mfg[None] / (a0[None] * torch.exp(shifts)[:, None] + bsum[None])
    n = (p > net.cfg.conf_thresh).sum(1)
    margin = (p - net.cfg.conf_thresh).abs().min(1).values
    ok = (n >= 30) & (n <= 120)
    best = None
    if bool(ok.any()):
        i = int(torch.argmax(torch.where(ok, margin, torch.full_like(margin, -1.0))))
        best = (float(margin[i]), float(shifts[i]))
    if best is None:
        return False
    with torch.no_grad():
        b = head.conf_layer.bias.view(-1, C)
        b[:, 0] += best[1]
    return True


def margins(out, det, d, cfg, up) -> dict:
    """The distances of every discrete decision from its threshold."""
    conf = out["conf"][0]
    best = conf[:, 1:].max(1).values
    m_conf = float((best - cfg.conf_thresh).abs().min())
    boxes = decode(out["loc"][0], out["priors"])
    keep = best > cfg.conf_thresh
    scores = conf[keep][:, 1:].t()            # [C-1, K]
    b = boxes[keep]
    s, idx = torch.sort(scores, dim=1, descending=True, stable=True)
    k = min(cfg.nms_top_k, s.shape[1])
    m_iou = math.inf
    m_pair = math.inf
    m_topk = math.inf if s.shape[1] <= cfg.nms_top_k else float(
        ((s[:, k - 1] - s[:, k]).abs() / s[:, k - 1]).min())
    # only pairs that could matter: the higher score reaches half the lowest final score
    relevant = 0.5 * float(d.box_scores.min()) if len(d) else 0.0
    for c in range(s.shape[0]):
        bb = b[idx[c, :k]]
        iou = jaccard(bb, bb).triu(1)
        iu = torch.triu(torch.ones_like(iou, dtype=torch.bool), 1)
        if iu.any():
            m_iou = min(m_iou, float((iou[iu] - cfg.nms_thresh).abs().min()))
            # score gaps of overlapping pairs (their order decides who suppresses whom)
            sc = s[c, :k]
            ov = iu & (iou > cfg.nms_thresh) & (sc[:, None] >= relevant)
            if ov.any():
                gap = ((sc[:, None] - sc[None, :]).abs() / sc[:, None])[ov]
                m_pair = min(m_pair, float(gap.min()))
    # final sort: relative gaps between consecutive kept scores (order and top-100 cut);
    # float32 errors of softmax scores are relative (a logit error e changes p by ~p*e)
    def rel_gaps(v):
        v = torch.sort(v, descending=True).values
        return float(((v[:-1] - v[1:]).abs() / v[:-1].clamp_min(1e-12)).min()) if len(v) > 1 else math.inf
    allk = fast_nms(b, torch.zeros(b.shape[0], 1), scores, cfg.nms_thresh, cfg.nms_top_k,
                    10 ** 9)[3]
    m_final = rel_gaps(allk[: cfg.max_num_detections + 1])
    m_mask_order = rel_gaps(d.mask_scores)
    near = int(((up - 0.5).abs() < 1e-4).sum())
    return {"conf_thresh": m_conf, "nms_iou": m_iou, "overlap_score_rel_gap": m_pair,
            "top_k_cut_rel_gap": m_topk, "final_score_rel_gap": m_final,
            "mask_score_rel_gap": m_mask_order,
            "mask_pixels_within_1e-4_of_0.5": near}


def margins_ok(mg: dict) -> bool:
    """Margins well above what float32 in OpenCV produces (cv2 vs PyTorch on this fixture:
    raw outputs ~1e-4 absolute, scores ~5e-5 relative)."""
    return (mg["conf_thresh"] > 5e-4 and mg["nms_iou"] > 1e-3
            and mg["overlap_score_rel_gap"] > 2e-4 and mg["top_k_cut_rel_gap"] > 2e-4
            and mg["final_score_rel_gap"] > 2e-4 and mg["mask_score_rel_gap"] > 2e-4
            and mg["mask_pixels_within_1e-4_of_0.5"] <= 20)


def write_f32(path, a):
    np.ascontiguousarray(np.asarray(a, dtype="<f4")).tofile(path)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    t0 = time.time()
    torch.set_num_threads(2)
    os.makedirs(a.out, exist_ok=True)
    # the light config, narrowed (same graph, fewer channels: a small file, a fast CI run)
    cfg = get_config("yolact_plus_resnet18_light", input_size=INPUT, width=0.25,
                     fpn_features=32, proto_channels=32, head_channels=32)
    rgb = make_image(a.seed)
    x = preprocess(rgb, cfg.input_size, cfg.input_size, cfg.mean_bgr, cfg.std_bgr)

    for attempt in range(20):
        torch.manual_seed(a.seed * 1000 + attempt)
        g = torch.Generator().manual_seed(a.seed * 1000 + attempt)
        net = Yolact(cfg)
        randomize(net, g, x)
        if not calibrate_heads(net, x, g):
            continue
        net.eval()
        with torch.no_grad():
            out = net(x)
            det = detect(out["loc"][0], out["conf"][0], out["mask"][0], out["priors"],
                         cfg.conf_thresh, cfg.nms_thresh, cfg.nms_top_k, cfg.max_num_detections)
            d = postprocess(det, out["proto"][0], FRAME_W, FRAME_H, net.maskiou_net,
                            cfg.rescore_mask)
            up = torch.nn.functional.interpolate(d.proto_masks[None], (FRAME_H, FRAME_W),
                                                 mode="bilinear", align_corners=False)[0]
        mg = margins(out, det, d, cfg, up)
        ncls = len(set(d.classes.tolist()))
        if margins_ok(mg) and len(d) >= 5 and ncls >= 3:
            break
        print(f"attempt {attempt}: margins {mg}, {len(d)} detections, {ncls} classes: redraw")
    else:
        raise SystemExit("no weights with safe margins found")

    inst = final_instances(d, cfg.class_names, cfg.class_ids, 0.0)
    prov = {"fixture": "make_parity_fixture.py", "seed": a.seed, "attempt": attempt,
            "weights": "random (see make_parity_fixture.py)"}
    mf = export.export_model(net, os.path.join(a.out, "model.yolact"), prov)

    import cv2
    cv2.imwrite(os.path.join(a.out, "image.png"), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    write_f32(os.path.join(a.out, "input.f32"), x.numpy())
    write_f32(os.path.join(a.out, "priors.f32"), out["priors"].numpy())
    for k in ("loc", "conf", "mask", "proto"):
        write_f32(os.path.join(a.out, f"raw_{k}.f32"), out[k].numpy())
    with torch.no_grad():
        mi = net.maskiou_net(d.proto_masks.unsqueeze(1))
    write_f32(os.path.join(a.out, "maskiou_in.f32"), d.proto_masks.unsqueeze(1).numpy())
    write_f32(os.path.join(a.out, "maskiou_out.f32"), mi.numpy())

    # standalone DCN cases (torchvision oracle)
    dcn_files = {}
    gd = torch.Generator().manual_seed(a.seed + 7)
    for stride in (1, 2):
        cin, cout, h, w = 5, 6, 9, 11
        xx = torch.randn(1, cin, h, w, generator=gd)
        ho, wo = (h + 2 - 3) // stride + 1, (w + 2 - 3) // stride + 1
        om = torch.randn(1, 27, ho, wo, generator=gd)
        om[:, :18] *= 3.0                         # offsets of several pixels, many outside
        ww = torch.randn(cout, cin, 3, 3, generator=gd) * 0.3
        bb = torch.randn(cout, generator=gd)
        yy = torchvision.ops.deform_conv2d(xx, om[:, :18], ww, bb, stride=stride, padding=1,
                                           dilation=1, mask=torch.sigmoid(om[:, 18:]))
        p = f"dcn_s{stride}_"
        for k, v in (("x", xx), ("om", om), ("w", ww), ("b", bb), ("y", yy)):
            write_f32(os.path.join(a.out, p + k + ".f32"), v.numpy())
        dcn_files[f"stride{stride}"] = {
            "stride": stride, "padding": 1, "dilation": 1,
            "files": {k: {"file": p + k + ".f32", "shape": list(v.shape)}
                      for k, v in (("x", xx), ("om", om), ("w", ww), ("b", bb), ("y", yy))},
            "tolerance_abs": 1e-4}

    # detections
    masks = d.masks.numpy().astype(np.uint8)
    masks.tofile(os.path.join(a.out, "masks.u8"))
    dets = []
    for i in range(len(d)):
        c = int(d.classes[i])
        mk = masks[i].astype(bool)
        ys, xs = np.nonzero(mk)
        dets.append({
            "index": i, "class_index": c + 1, "class_id": int(cfg.class_ids[c]),
            "class_name": cfg.class_names[c],
            "box_score": float(d.box_scores[i]), "mask_score": float(d.mask_scores[i]),
            "maskiou": float(d.maskiou[i]), "prior_index": int(d.prior_index[i]),
            "box_norm": [float(v) for v in d.boxes_norm[i]],
            "box_px": [float(v) for v in d.boxes_px[i]],
            "box_sanitized": [float(v) for v in d.boxes_sanitized[i]],
            "mask_area": int(mk.sum()),
            "tight_box": None if ys.size == 0 else [int(xs.min()), int(ys.min()),
                                                    int(xs.max()) + 1, int(ys.max()) + 1],
        })
    order = [int(j) for j in np.argsort(-d.mask_scores.numpy(), kind="stable")
             if dets[j]["mask_area"] > 0]
    detjs = {"frame_width": FRAME_W, "frame_height": FRAME_H, "score_threshold": 0.0,
             "num_detections": len(d), "detections": dets, "final_order": order,
             "final": [{"index": j, "class_id": dets[j]["class_id"],
                        "class_name": dets[j]["class_name"], "score": dets[j]["mask_score"],
                        "tight_box": dets[j]["tight_box"]} for j in order]}
    assert [f["index"] for f in detjs["final"]] == order and len(order) == len(inst)
    with open(os.path.join(a.out, "detections.json"), "w") as f:
        json.dump(detjs, f, indent=1)

    # what OpenCV 4.6 (Python, numpy DCN custom layer) gives for the same graphs: a reference
    # for the C++ tolerances
    outs = export.cv2_run(mf.main_onnx, {"input": x.numpy()}, ["loc", "conf", "mask", "proto"])
    cv2_err = {k: float(np.abs(v - out[k].numpy()).max())
               for k, v in zip(["loc", "conf", "mask", "proto"], outs)}
    (mi_cv,) = export.cv2_run(mf.maskiou_onnx, {"masks": d.proto_masks.unsqueeze(1).numpy()},
                              ["maskiou"])
    cv2_err["maskiou"] = float(np.abs(mi_cv - mi.numpy()).max())

    N = int(out["priors"].shape[0])
    C = cfg.num_classes
    hp, wp = int(out["proto"].shape[1]), int(out["proto"].shape[2])
    D = len(d)
    meta = mf.meta
    parity = {
        "description": "YOLACT++ C++/PyTorch parity fixture (docs/yolact.md, 'Parity fixture')",
        "seed": a.seed, "attempt": attempt,
        "config": meta["config"], "input_width": INPUT, "input_height": INPUT,
        "frame_width": FRAME_W, "frame_height": FRAME_H,
        "num_priors": N, "num_classes": C, "proto_height": hp, "proto_width": wp,
        "num_detections": D, "num_final": len(order),
        "endianness": "little", "layout": "row-major (C order)",
        "files": {
            "model.yolact": {"what": "the model (random weights)"},
            "image.png": {"what": "RGB frame (8-bit, 3 channels)", "shape": [FRAME_H, FRAME_W, 3]},
            "input.f32": {"dtype": "float32", "shape": [1, 3, INPUT, INPUT],
                          "what": "preprocessed input: bilinear half-pixel resize, BGR, (x-mean)/std",
                          "tolerance_abs": 1e-3},
            "priors.f32": {"dtype": "float32", "shape": [N, 4], "what": "cx, cy, w, h",
                           "tolerance_abs": 1e-6},
            "raw_loc.f32": {"dtype": "float32", "shape": [1, N, 4], "tolerance_abs": 1e-3},
            "raw_conf.f32": {"dtype": "float32", "shape": [1, N, C], "what": "softmax",
                             "tolerance_abs": 2e-4},
            "raw_mask.f32": {"dtype": "float32", "shape": [1, N, 32], "what": "tanh",
                             "tolerance_abs": 1e-3},
            "raw_proto.f32": {"dtype": "float32", "shape": [1, hp, wp, 32], "what": "ReLU",
                              "tolerance_abs": 1e-3},
            "maskiou_in.f32": {"dtype": "float32", "shape": [D, 1, hp, wp],
                               "what": "cropped sigmoid masks of the detections (mask-IoU input)",
                               "tolerance_abs": 1e-4},
            "maskiou_out.f32": {"dtype": "float32", "shape": [D, C - 1],
                                "what": "mask-IoU graph output", "tolerance_abs": 1e-4},
            "masks.u8": {"dtype": "uint8", "shape": [D, FRAME_H, FRAME_W],
                         "what": "binary full-resolution masks (0/1) in detections.json order",
                         "tolerance": "per mask at most max(5, 0.2 %) differing pixels"},
            "detections.json": {
                "what": "Fast NMS output in order (box score descending); 'final' = step 6 "
                        "with score_threshold 0 (empty masks dropped, mask score descending)",
                "tolerance": {"count_and_classes": "exact", "box_score": 2e-4,
                              "mask_score": 2e-4, "box_px": 0.05, "box_sanitized": 0.05,
                              "tight_box": 1}},
        },
        "cv2_python_max_abs_err": cv2_err,
        "dcn": dcn_files,
        "margins": mg,
        "seconds": round(time.time() - t0, 2),
    }
    with open(os.path.join(a.out, "parity.json"), "w") as f:
        json.dump(parity, f, indent=1)
    print(f"parity fixture in {a.out}: {D} detections of {len(set(d.classes.tolist()))} classes, "
          f"{len(order)} final, attempt {attempt}, {time.time() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
