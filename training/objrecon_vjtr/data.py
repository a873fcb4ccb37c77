"""Learned-VJTR training crops from scenes in the YCB-Video layout.

Real ../shared scenes: ground-truth depth and owner from `objrecon gt-depth` (the eval
rasteriser over the posed meshes), read from a separate folder. `objrecon synth` scenes carry
NNNNNN-depth-gt.png themselves and their label.png is the rasterised owner.
A target cell is a mask cell whose ground-truth owner is the object; its target is
(z_gt - z_med) / SCALE. Scenes are split whole (see train.py: 0002 is held out)."""
import glob
import os

import cv2
import numpy as np
import scipy.io

from . import crops

MIN_AREA = 50  # instances with fewer mask pixels are skipped (as ReconstructParams)


def frame_ids(scene):
    return sorted(os.path.basename(p)[:-len("-color.png")] for p in glob.glob(os.path.join(scene, "*-color.png")))


def read_depth(path, factor):
    d = cv2.imread(path, cv2.IMREAD_UNCHANGED)
    if d is None or d.dtype != np.uint16:
        raise ValueError(f"{path}: not a 16-bit depth PNG")
    return (d.astype(np.float64) / factor).astype(np.float32)


def read_frame(scene, fid, gt_dir=None):
    """(color RGB, depth, label, gt depth, gt owner) of one frame."""
    color = cv2.imread(os.path.join(scene, fid + "-color.png"), cv2.IMREAD_COLOR)
    if color is None:
        raise ValueError(f"{scene}/{fid}-color.png: unreadable")
    color = color[:, :, ::-1].copy()
    meta = scipy.io.loadmat(os.path.join(scene, fid + "-meta.mat"))
    factor = float(np.asarray(meta["factor_depth"]).ravel()[0])
    depth = read_depth(os.path.join(scene, fid + "-depth.png"), factor)
    label = cv2.imread(os.path.join(scene, fid + "-label.png"), cv2.IMREAD_UNCHANGED)
    if gt_dir is None:
        gt = read_depth(os.path.join(scene, fid + "-depth-gt.png"), factor)
        owner = label
    else:
        gt = read_depth(os.path.join(gt_dir, fid + "-depth-gt.png"), 10000.0)
        owner = cv2.imread(os.path.join(gt_dir, fid + "-owner-gt.png"), cv2.IMREAD_UNCHANGED)
    return color, depth, label.astype(np.int32), gt, owner.astype(np.int32)


def frame_crops(color, depth, label, gt, owner, n):
    """Crops of every labelled instance of one frame: list of (class id, crop dict, target, tmask)."""
    out = []
    for c in np.unique(label):
        if c == 0:
            continue
        mask = label == c
        if mask.sum() < MIN_AREA:
            continue
        cr = crops.build_crop(color, depth, mask, n)
        if cr is None:
            continue
        uu, vv = np.meshgrid(cr["us"], cr["vs"])
        h, w = depth.shape
        uc, vc = np.clip(uu, 0, w - 1), np.clip(vv, 0, h - 1)
        g = np.where(cr["inside"], gt[vc, uc], 0).astype(np.float32)
        tmask = cr["m"] & (owner[vc, uc] == c) & (g > 0)
        t = np.where(tmask, (g - cr["z_med"]) / crops.SCALE, 0).astype(np.float32)
        out.append((int(c), cr, t, tmask))
    return out


def build_scene(scene, n=64, gt_dir=None, max_frames=None):
    """All crops of a scene as arrays: x (K, 7, n, n) float16, t (K, n, n) float32, tmask (K, n, n)
    bool, z_med (K,), cls (K,), frame (K,) index."""
    xs, ts, tms, zs, cl, fr = [], [], [], [], [], []
    ids = frame_ids(scene)
    if max_frames:
        ids = ids[:max_frames]
    for k, fid in enumerate(ids):
        for c, cr, t, tm in frame_crops(*read_frame(scene, fid, gt_dir), n):
            xs.append(cr["x"].astype(np.float16))
            ts.append(t)
            tms.append(tm)
            zs.append(cr["z_med"])
            cl.append(c)
            fr.append(k)
    if not xs:
        raise ValueError(f"{scene}: no instance crops")
    return {"x": np.stack(xs), "t": np.stack(ts), "tmask": np.stack(tms), "z_med": np.array(zs, np.float32),
            "cls": np.array(cl, np.int16), "frame": np.array(fr, np.int32)}


def save(path, d):
    tmp = path + ".tmp.npz"
    np.savez(tmp, **d)
    os.replace(tmp, path)


def load(paths):
    parts = [dict(np.load(p)) for p in paths]
    return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
