"""Resumable CPU training of the learned-VJTR network on crop sets built by `build_dataset`.

  python3 -m objrecon_vjtr.train --train A.npz B.npz --val held.npz --out DIR --combo CDM
        --depth 18 --iters 2000 [--batch 32] [--seconds S]

DIR/ckpt.pt is written every --ckpt-every iterations and at the end (atomically); a rerun with
the same DIR resumes from it. Loss (Eq. (9), K learned): Huber (1 mm) of the corrected depth
against the ground truth over the target cells, plus the binary cross-entropy of the confidence
against "within CONF_MM of the truth". DIR/val.json holds the held-out errors at the end."""
import argparse
import json
import os
import time

import numpy as np
import torch
import torch.nn.functional as F

from . import crops, data
from .model import NetConfig, VjtrNet, param_count

CONF_MM = 5.0


def losses(net, x, t, tm):
    r, logit = net.forward_logits(x)
    e_mm = (r - t) * (float(crops.SCALE) * 1000.0)
    w = tm.float()
    n = w.sum().clamp(min=1.0)
    depth_loss = (F.smooth_l1_loss(e_mm, torch.zeros_like(e_mm), reduction="none", beta=1.0) * w).sum() / n
    good = (e_mm.detach().abs() < CONF_MM).float()
    conf_loss = (F.binary_cross_entropy_with_logits(logit, good, reduction="none") * w).sum() / n
    return depth_loss, conf_loss


def select(x, combo):
    return x[:, list(crops.COMBOS[combo])]


@torch.no_grad()
def evaluate(net, d, combo, min_conf=0.5, batch=128):
    """Held-out errors over the target cells, mm: the network, raw depth, and kept share."""
    net.eval()
    errs, raw_errs, confs = [], [], []
    for i in range(0, len(d["x"]), batch):
        x = torch.from_numpy(d["x"][i:i + batch].astype(np.float32))
        out = net(select(x, combo)).numpy()
        t, tm = d["t"][i:i + batch], d["tmask"][i:i + batch]
        xr = d["x"][i:i + batch].astype(np.float32)
        valid_raw = xr[:, 4] < 0.5
        e = np.abs(out[:, 0] - t) * float(crops.SCALE) * 1000
        er = np.abs(xr[:, 3] - t) * float(crops.SCALE) * 1000
        errs.append(e[tm])
        raw_errs.append(er[tm & valid_raw])
        confs.append(out[:, 1][tm])
    e, er, c = np.concatenate(errs), np.concatenate(raw_errs), np.concatenate(confs)
    keep = c >= min_conf
    net.train()
    return {"cells": int(e.size), "mean_mm": float(e.mean()), "max_mm": float(e.max()),
            "kept_mean_mm": float(e[keep].mean()) if keep.any() else float("nan"),
            "kept_max_mm": float(e[keep].max()) if keep.any() else float("nan"),
            "kept_pct": float(100.0 * keep.mean()), "raw_mean_mm": float(er.mean()), "raw_max_mm": float(er.max())}


def save_atomic(obj, path):
    tmp = path + ".tmp"
    torch.save(obj, tmp)
    os.replace(tmp, path)


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--train", nargs="+", required=True)
    ap.add_argument("--share", nargs="*", type=float, default=[],
                    help="sampling share of each --train file (default: in proportion to its crops)")
    ap.add_argument("--val", nargs="*", default=[])
    ap.add_argument("--out", required=True)
    ap.add_argument("--combo", default="CDM", choices=sorted(crops.COMBOS))
    ap.add_argument("--depth", type=int, default=18)
    ap.add_argument("--width", type=int, default=8)
    ap.add_argument("--iters", type=int, default=2000)
    ap.add_argument("--seconds", type=float, default=0, help="also stop after this much training time (0 = no limit)")
    ap.add_argument("--stop-at", type=int, default=0,
                    help="stop this run after iteration N (the schedule stays that of --iters; resume later)")
    ap.add_argument("--batch", type=int, default=32)
    ap.add_argument("--lr", type=float, default=2e-3)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--ckpt-every", type=int, default=200)
    a = ap.parse_args(argv)
    torch.set_num_threads(a.threads)
    os.makedirs(a.out, exist_ok=True)
    parts = [dict(np.load(p)) for p in a.train]
    tr = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    sizes = np.array([len(p["x"]) for p in parts], np.float64)
    if a.share and len(a.share) != len(parts):
        raise SystemExit("--share needs one value per --train file")
    share = np.array(a.share, np.float64) if a.share else sizes
    prob = np.concatenate([np.full(int(k), s / k) for k, s in zip(sizes, share / share.sum())])
    prob /= prob.sum()
    ch = crops.COMBOS[a.combo]
    cfg = NetConfig(depth=a.depth, width=a.width, in_channels=len(ch), depth_index=ch.index(3),
                    size=tr["x"].shape[-1])
    torch.manual_seed(a.seed)
    net = VjtrNet(cfg)
    opt = torch.optim.AdamW(net.parameters(), lr=a.lr, weight_decay=1e-4)
    ckpt_path = os.path.join(a.out, "ckpt.pt")
    it, spent = 0, 0.0
    rng = np.random.default_rng(a.seed)
    if os.path.exists(ckpt_path):
        ck = torch.load(ckpt_path)
        if ck["cfg"] != cfg.to_dict() or ck["combo"] != a.combo:
            raise SystemExit(f"{ckpt_path}: checkpoint of another configuration")
        net.load_state_dict(ck["model"])
        opt.load_state_dict(ck["opt"])
        it, spent = ck["iter"], ck["seconds"]
        rng.bit_generator.state = ck["rng"]
        print(f"resumed at iteration {it}")
    sched = lambda i: a.lr * 0.5 * (1 + np.cos(np.pi * min(1.0, i / max(1, a.iters))))
    log = open(os.path.join(a.out, "log.jsonl"), "a")
    K = len(tr["x"])

    def checkpoint():
        save_atomic({"model": net.state_dict(), "opt": opt.state_dict(), "iter": it, "seconds": spent,
                     "rng": rng.bit_generator.state, "cfg": cfg.to_dict(), "combo": a.combo}, ckpt_path)

    net.train()
    end = min(a.iters, a.stop_at) if a.stop_at else a.iters
    while it < end and not (a.seconds and spent >= a.seconds):
        t0 = time.time()
        idx = rng.choice(K, a.batch, p=prob)
        x = tr["x"][idx].astype(np.float32)
        t, tm = tr["t"][idx], tr["tmask"][idx]
        flip = rng.random(a.batch) < 0.5  # horizontal flips
        x[flip], t[flip], tm[flip] = x[flip][..., ::-1], t[flip][..., ::-1], tm[flip][..., ::-1]
        xb = select(torch.from_numpy(np.ascontiguousarray(x)), a.combo)
        for g in opt.param_groups:
            g["lr"] = sched(it)
        dl, cl = losses(net, xb, torch.from_numpy(np.ascontiguousarray(t)), torch.from_numpy(np.ascontiguousarray(tm)))
        opt.zero_grad()
        (dl + cl).backward()
        opt.step()
        it += 1
        spent += time.time() - t0
        if it % 50 == 0:
            log.write(json.dumps({"iter": it, "depth_loss": float(dl), "conf_loss": float(cl), "seconds": spent}) + "\n")
            log.flush()
        if it % a.ckpt_every == 0:
            checkpoint()
    checkpoint()
    res = {"iter": it, "train_seconds": spent, "params": param_count(net), "combo": a.combo, "cfg": cfg.to_dict()}
    if a.val and it >= a.iters:
        res["val"] = evaluate(net, data.load(a.val), a.combo)
    with open(os.path.join(a.out, "val.json"), "w") as f:
        json.dump(res, f, indent=1)
    print(json.dumps(res))


if __name__ == "__main__":
    main()
