"""Training augmentation on (RGB image, instance map, classes).

The instance map is uint8 [H, W] (0 = none, k = instance k) and `classes[k-1]` is the class id
(1..21) of instance k (0 = dropped). Working on one instance map makes occlusion exact: whatever
is pasted on top overwrites the pixels of the instances underneath.

Steps (`augment`): blur, photometric jitter (brightness, contrast, saturation, hue, noise), zoom out
(expand onto a mean-colour canvas), random crop (zoom in, keeps ~4:3), horizontal flip, resize to
the network input, and the minimum-area filter. `copy_paste` cuts labelled objects out of the
training frames (real 0000/0001 and rendered; the held-out scene is never in the bank, see
`data.assert_not_heldout`) and pastes them, scaled, rotated, flipped and colour-jittered, onto
the current background frame.
"""
from dataclasses import dataclass

import cv2
import numpy as np

MEAN_RGB = (123.68, 116.78, 103.94)


@dataclass
class AugmentConfig:
    # photometric (whole image)
    p_photometric: float = 0.9
    brightness: float = 24.0         # +- delta in 0..255
    contrast: tuple = (0.7, 1.3)
    saturation: tuple = (0.7, 1.3)
    hue: float = 6.0                 # +- degrees; colour identifies YCB objects, keep it small
    noise_std: float = 3.0           # gaussian pixel noise (max std), sensor-like
    p_blur: float = 0.3              # gaussian blur (renders are sharper than the real sensors)
    blur_sigma: tuple = (0.4, 1.2)
    # geometry
    p_expand: float = 0.3
    expand_max: float = 1.8
    p_crop: float = 0.5
    crop_min: float = 0.5            # crop width as a share of the image width
    p_mirror: float = 0.5
    # copy-paste
    p_real_background: float = 0.4   # share of real backgrounds when rendered frames exist
    p_paste_real: float = 0.8
    p_paste_rendered: float = 0.5
    paste_min: int = 1
    paste_max: int = 4
    p_paste_source_real: float = 0.3  # share of real cut-outs when rendered ones exist (those
    #                                   cover only the 7 classes of 0000/0001; renders cover all 21)
    paste_scale: tuple = (0.6, 1.4)
    paste_rot: float = 35.0          # +- degrees
    paste_hue: float = 4.0
    paste_brightness: float = 20.0
    paste_contrast: tuple = (0.8, 1.2)
    paste_min_area: int = 400        # cut-out candidates: visible pixels at cache resolution
    min_area_cache: int = 30         # instances left smaller after pasting are dropped


def label_to_instances(label):
    """Class-id label map (each class once) -> (instance map, classes)."""
    cls = [int(c) for c in np.unique(label) if c > 0]
    lut = np.zeros(256, np.uint8)
    for k, c in enumerate(cls, start=1):
        lut[c] = k
    return lut[label], cls


def drop_small(inst, classes, min_area):
    """Set instances with fewer than min_area pixels to none (pixels 0, class 0)."""
    classes = list(classes)
    if not classes:
        return inst, classes
    counts = np.bincount(inst.ravel(), minlength=len(classes) + 1)
    lut = np.arange(256, dtype=np.uint8)
    changed = False
    for k in range(1, len(classes) + 1):
        if classes[k - 1] > 0 and counts[k] < min_area:
            classes[k - 1] = 0
            lut[k] = 0
            changed = True
    if changed:
        inst = lut[inst]
    return inst, classes


# ---------------------------------------------------------------------------------------------
# photometric
# ---------------------------------------------------------------------------------------------
def jitter_colour(img, rng, brightness, contrast, saturation, hue):
    """img RGB uint8 or float -> float32 RGB in 0..255 (not clipped)."""
    x = img.astype(np.float32)
    ops = [0, 1, 2, 3]
    rng.shuffle(ops)
    for op in ops:
        if op == 0 and brightness > 0:
            x += rng.uniform(-brightness, brightness)
        elif op == 1 and contrast[1] > contrast[0]:
            x *= rng.uniform(*contrast)
        elif op in (2, 3):
            s = rng.uniform(*saturation) if (op == 2 and saturation[1] > saturation[0]) else 1.0
            hd = rng.uniform(-hue, hue) if (op == 3 and hue > 0) else 0.0
            if s == 1.0 and hd == 0.0:
                continue
            hsv = cv2.cvtColor(np.clip(x, 0, 255) / 255.0, cv2.COLOR_RGB2HSV)
            hsv[..., 0] = (hsv[..., 0] + hd) % 360.0
            hsv[..., 1] = np.clip(hsv[..., 1] * s, 0, 1)
            x = cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB) * 255.0
    return x


def photometric(img, rng, cfg):
    if rng.random() < cfg.p_blur:
        img = cv2.GaussianBlur(img, (0, 0), rng.uniform(*cfg.blur_sigma))
    if rng.random() >= cfg.p_photometric:
        return img
    x = jitter_colour(img, rng, cfg.brightness, cfg.contrast, cfg.saturation, cfg.hue)
    if cfg.noise_std > 0:
        x += rng.normal(0, rng.uniform(0, cfg.noise_std), x.shape).astype(np.float32)
    return np.clip(x, 0, 255).astype(np.uint8)


# ---------------------------------------------------------------------------------------------
# geometry
# ---------------------------------------------------------------------------------------------
def expand(img, inst, rng, max_ratio):
    h, w = inst.shape
    r = rng.uniform(1.0, max_ratio)
    H, W = int(round(h * r)), int(round(w * r))
    y0 = int(rng.integers(0, H - h + 1))
    x0 = int(rng.integers(0, W - w + 1))
    out = np.empty((H, W, 3), np.uint8)
    out[:] = np.array(MEAN_RGB, np.uint8)
    out[y0:y0 + h, x0:x0 + w] = img
    oi = np.zeros((H, W), np.uint8)
    oi[y0:y0 + h, x0:x0 + w] = inst
    return out, oi


def random_crop(img, inst, rng, min_share):
    h, w = inst.shape
    cw = int(round(w * rng.uniform(min_share, 1.0)))
    ch = int(round(min(h, cw * h / w * rng.uniform(0.85, 1.18))))
    cw, ch = max(cw, 8), max(ch, 8)
    x0 = int(rng.integers(0, w - cw + 1))
    y0 = int(rng.integers(0, h - ch + 1))
    return img[y0:y0 + ch, x0:x0 + cw], inst[y0:y0 + ch, x0:x0 + cw]


def augment(img, inst, classes, rng, cfg, out_size, min_area_out):
    """The full per-image augmentation; returns (rgb [S, S, 3], inst [S, S], classes)."""
    img = photometric(img, rng, cfg)
    if rng.random() < cfg.p_expand:
        img, inst = expand(img, inst, rng, cfg.expand_max)
    if rng.random() < cfg.p_crop:
        img, inst = random_crop(img, inst, rng, cfg.crop_min)
    if rng.random() < cfg.p_mirror:
        img, inst = img[:, ::-1], inst[:, ::-1]
    oh, ow = out_size
    img = cv2.resize(np.ascontiguousarray(img), (ow, oh), interpolation=cv2.INTER_LINEAR)
    inst = cv2.resize(np.ascontiguousarray(inst), (ow, oh), interpolation=cv2.INTER_NEAREST)
    inst, classes = drop_small(inst, classes, min_area_out)
    return img, inst, classes


# ---------------------------------------------------------------------------------------------
# copy-paste
# ---------------------------------------------------------------------------------------------
class ObjectBank:
    """Cut-out candidates: every instance of the training frames with >= min_area visible
    pixels at cache resolution. frames: list of (SceneCache, index, is_real)."""

    def __init__(self, frames, min_area=400):
        self.frames = frames
        self.by_source = {True: {}, False: {}}     # is_real -> class -> [(frame k, box)]
        for k, (cache, i, real) in enumerate(frames):
            for c, area, x1, y1, x2, y2 in cache.instances[i]:
                if area >= min_area:
                    self.by_source[real].setdefault(c, []).append((k, (x1, y1, x2, y2)))
        self.count = sum(len(v) for d in self.by_source.values() for v in d.values())

    def __len__(self):
        return self.count

    def draw(self, rng, p_real, avoid=(), exclude_frame=None, tries=6):
        have_real = bool(self.by_source[True])
        have_rend = bool(self.by_source[False])
        if not (have_real or have_rend):
            return None
        best = None
        for _ in range(tries):
            real = have_real and (not have_rend or rng.random() < p_real)
            d = self.by_source[real]
            cls = sorted(d)
            c = cls[int(rng.integers(len(cls)))]          # class-balanced
            lst = d[c]
            k, box = lst[int(rng.integers(len(lst)))]
            if k == exclude_frame:
                continue
            best = (k, c, box)
            if c not in avoid:
                break
        return best

    def cut(self, entry):
        """(patch RGB uint8, mask float32) of the object, cropped to its box."""
        k, c, (x1, y1, x2, y2) = entry
        cache, i, _ = self.frames[k]
        patch = np.array(cache.images[i, y1:y2, x1:x2])
        mask = (np.asarray(cache.labels[i, y1:y2, x1:x2]) == c).astype(np.float32)
        return patch, mask


def _warp(patch, mask, scale, angle, flip):
    if flip:
        patch, mask = patch[:, ::-1], mask[:, ::-1]
    h, w = mask.shape
    M = cv2.getRotationMatrix2D((w / 2.0, h / 2.0), angle, scale)
    cos, sin = abs(M[0, 0]), abs(M[0, 1])
    nw = max(1, int(np.ceil(h * sin + w * cos)))
    nh = max(1, int(np.ceil(h * cos + w * sin)))
    M[0, 2] += nw / 2.0 - w / 2.0
    M[1, 2] += nh / 2.0 - h / 2.0
    p = cv2.warpAffine(np.ascontiguousarray(patch), M, (nw, nh), flags=cv2.INTER_LINEAR,
                       borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    m = cv2.warpAffine(np.ascontiguousarray(mask), M, (nw, nh), flags=cv2.INTER_LINEAR,
                       borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    return p, m


def paste(img, inst, classes, patch, mask, cls, x0, y0):
    """Paste patch/mask (soft edges) with its top-left at (x0, y0), clipped to the image; the
    new instance (class cls) occludes what lies beneath. In place; returns classes."""
    H, W = inst.shape
    ph, pw = mask.shape
    ax0, ay0 = max(0, x0), max(0, y0)
    ax1, ay1 = min(W, x0 + pw), min(H, y0 + ph)
    if ax1 <= ax0 or ay1 <= ay0 or len(classes) >= 254:
        return classes
    sub_m = mask[ay0 - y0:ay1 - y0, ax0 - x0:ax1 - x0]
    sub_p = patch[ay0 - y0:ay1 - y0, ax0 - x0:ax1 - x0].astype(np.float32)
    hard = sub_m > 0.5
    if not hard.any():
        return classes
    alpha = cv2.GaussianBlur(sub_m, (3, 3), 0)[..., None]
    region = img[ay0:ay1, ax0:ax1].astype(np.float32)
    img[ay0:ay1, ax0:ax1] = np.clip(alpha * sub_p + (1 - alpha) * region, 0, 255).astype(np.uint8)
    classes = list(classes) + [int(cls)]
    inst[ay0:ay1, ax0:ax1][hard] = len(classes)
    return classes


def copy_paste(img, inst, classes, bank, rng, n, cfg, exclude_frame=None):
    """Paste n objects from the bank onto img/inst (copies); drop occluded-away instances."""
    img = np.array(img, np.uint8)
    inst = np.array(inst, np.uint8)
    classes = list(classes)
    H, W = inst.shape
    for _ in range(n):
        present = {c for c in classes if c > 0}
        entry = bank.draw(rng, cfg.p_paste_source_real, avoid=present, exclude_frame=exclude_frame)
        if entry is None:
            break
        patch, mask = bank.cut(entry)
        patch = np.clip(jitter_colour(patch, rng, cfg.paste_brightness, cfg.paste_contrast,
                                      (0.85, 1.15), cfg.paste_hue), 0, 255).astype(np.uint8)
        ph, pw = mask.shape
        scale = rng.uniform(*cfg.paste_scale)
        scale = min(scale, 0.7 * min(H, W) / max(ph, pw, 1))
        angle = rng.uniform(-cfg.paste_rot, cfg.paste_rot)
        p, m = _warp(patch, mask, scale, angle, bool(rng.random() < 0.5))
        mh, mw = m.shape
        cx = int(rng.integers(0, W))
        cy = int(rng.integers(int(0.15 * H), H))         # mostly on the table, below the top
        classes = paste(img, inst, classes, p, m, entry[1], cx - mw // 2, cy - mh // 2)
    inst, classes = drop_small(inst, classes, cfg.min_area_cache)
    return img, inst, classes
