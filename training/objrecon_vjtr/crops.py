"""The per-object input crop of learned VJTR (docs/vjtr-learned.md "Crop"); the C++ twin is
src/vjtr_dnn/crop.cpp and both must give the same numbers.

Crop of an instance with mask bbox [u0, u1) x [v0, v1) (pixels), side m = max(u1-u0, v1-v0):
  pad = max(2, m // 8); S = m + 2 pad; cu0 = (u0 + u1 - S) // 2; cv0 = (v0 + v1 - S) // 2.
Cell (i, j) of the N x N crop samples image pixel
  u = cu0 + ((2 j + 1) S) // (2 N),  v = cv0 + ((2 i + 1) S) // (2 N)     (nearest).
Outside the image: no mask, no colour, no depth. Depth is valid in [0.1, 10] m.
z_med = the lower median of the valid depth of the mask cells (no such cell: no crop).
Channels (float32), in this order:
  0-2 C: RGB' / 255 inside the mask, 0 elsewhere (the paper's segmented RGB image)
  3   D: clip((z - z_med) / SCALE, -4, 4) where depth is valid, 0 elsewhere
  4   hole: 1 where depth is invalid (or outside the image), else 0
  5   M: instance mask
  6   2DM: the mask's selected points, (u + A v) mod STRIDE == 0 (k = w / 5, A = 2)
Network output (B, 2, N, N): corrected relative depth r (depth = z_med + SCALE r) and
confidence in [0, 1].
"""
import numpy as np

SCALE = np.float32(0.05)      # metres per unit of D
CLIP = np.float32(4.0)
MIN_DEPTH, MAX_DEPTH = 0.1, 10.0
STRIDE, LATTICE_A = 5, 2
CHANNELS = ("r", "g", "b", "depth", "hole", "mask", "2dm")
COMBOS = {  # the input combinations of Table 3
    "CDM": (0, 1, 2, 3, 4, 5, 6),
    "CD": (0, 1, 2, 3, 4),
    "DM": (3, 4, 5, 6),
    "D": (3, 4),
}


def crop_geometry(bbox):
    """(cu0, cv0, S) of the square crop around bbox = (u0, v0, u1, v1), u1/v1 exclusive."""
    u0, v0, u1, v1 = (int(x) for x in bbox)
    m = max(u1 - u0, v1 - v0)
    pad = max(2, m // 8)
    s = m + 2 * pad
    return (u0 + u1 - s) // 2, (v0 + v1 - s) // 2, s


def sample_coords(cu0, cv0, s, n):
    """Image u (per column) and v (per row) that the n x n cells sample."""
    k = np.arange(n, dtype=np.int64)
    off = ((2 * k + 1) * s) // (2 * n)
    return cu0 + off, cv0 + off


def mask_bbox(mask):
    ys, xs = np.nonzero(mask)
    if len(xs) == 0:
        return None
    return int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1


def lower_median(values):
    v = np.sort(values.astype(np.float32))
    return v[(len(v) - 1) // 2]


def build_crop(color, depth, mask, n=64, bbox=None):
    """color (H, W, 3) uint8 RGB, depth (H, W) float32 metres, mask (H, W) bool.

    Returns a dict: x (7, n, n) float32, z_med (float32), geometry (cu0, cv0, S), us, vs (the
    sampled pixels), inside and m (n, n) bool; None when the mask has no valid depth."""
    if bbox is None:
        bbox = mask_bbox(mask)
    if bbox is None:
        return None
    h, w = depth.shape
    cu0, cv0, s = crop_geometry(bbox)
    us, vs = sample_coords(cu0, cv0, s, n)
    uu, vv = np.meshgrid(us, vs)
    inside = (uu >= 0) & (uu < w) & (vv >= 0) & (vv < h)
    uc, vc = np.clip(uu, 0, w - 1), np.clip(vv, 0, h - 1)
    m = inside & mask[vc, uc].astype(bool)
    z = np.where(inside, depth[vc, uc], np.float32(0)).astype(np.float32)
    valid = inside & np.isfinite(z) & (z >= MIN_DEPTH) & (z <= MAX_DEPTH)
    zm = z[m & valid]
    if zm.size == 0:
        return None
    z_med = lower_median(zm)
    x = np.zeros((7, n, n), np.float32)
    rgb = color[vc, uc].astype(np.float32) / np.float32(255)
    x[0:3] = np.where(m[None], rgb.transpose(2, 0, 1), np.float32(0))
    d = np.clip((np.where(valid, z, z_med) - z_med) / SCALE, -CLIP, CLIP)
    x[3] = np.where(valid, d, np.float32(0))
    x[4] = (~valid).astype(np.float32)
    x[5] = m.astype(np.float32)
    x[6] = (m & (((uu + LATTICE_A * vv) % STRIDE) == 0)).astype(np.float32)
    return {"x": x, "z_med": np.float32(z_med), "geometry": (cu0, cv0, s), "us": us, "vs": vs,
            "inside": inside, "m": m, "z": z, "valid": valid}


def sample_output(out, geometry, n, u, v):
    """Bilinear sample of an (C, n, n) output at image pixels u, v (arrays); returns (C, len)."""
    cu0, cv0, s = geometry
    x = (np.asarray(u, np.float64) - cu0 + 0.5) * n / s - 0.5
    y = (np.asarray(v, np.float64) - cv0 + 0.5) * n / s - 0.5
    x = np.clip(x, 0, n - 1)
    y = np.clip(y, 0, n - 1)
    x0 = np.minimum(np.floor(x).astype(np.int64), n - 2)
    y0 = np.minimum(np.floor(y).astype(np.int64), n - 2)
    fx, fy = x - x0, y - y0
    a = out[:, y0, x0] * (1 - fx) + out[:, y0, x0 + 1] * fx
    b = out[:, y0 + 1, x0] * (1 - fx) + out[:, y0 + 1, x0 + 1] * fx
    return a * (1 - fy) + b * fy
