"""Prior (anchor) boxes in the order of the network outputs (docs/yolact.md, official make_priors).

Level P3..P7; per level rows j then columns i; per location for each scale, for each aspect
ratio: x = (i+0.5)/conv_w, y = (j+0.5)/conv_h, w = scale*sqrt(ar)/max_size,
h = scale/sqrt(ar)/max_size (centre-size, normalised to the input).
"""

from __future__ import annotations

import math
from typing import List, Sequence, Tuple

import numpy as np
import torch


def conv_out(n: int, k: int, s: int, p: int) -> int:
    return (n + 2 * p - k) // s + 1


def level_sizes(input_h: int, input_w: int, num_downsample: int = 2) -> List[Tuple[int, int]]:
    """(conv_h, conv_w) of P3..P7 for a ResNet input of input_h x input_w."""
    def chain(n):
        n = conv_out(n, 7, 2, 3)   # conv1
        n = conv_out(n, 3, 2, 1)   # maxpool
        out = []
        for _ in range(3):          # C3, C4, C5 (stride-2 3x3, pad 1 / 1x1 stride 2 agree)
            n = conv_out(n, 3, 2, 1)
            out.append(n)
        for _ in range(num_downsample):
            n = conv_out(n, 3, 2, 1)
            out.append(n)
        return out
    return list(zip(chain(input_h), chain(input_w)))


def proto_size(input_h: int, input_w: int) -> Tuple[int, int]:
    h, w = level_sizes(input_h, input_w)[0]
    return 2 * h, 2 * w


def make_priors_np(conv_sizes: Sequence[Tuple[int, int]], scales: Sequence[Sequence[float]],
                   aspect_ratios: Sequence[float], max_size: float) -> np.ndarray:
    """[N, 4] float32 priors (cx, cy, w, h), computed in double then rounded once."""
    rows = []
    for (ch, cw), lvl_scales in zip(conv_sizes, scales):
        for j in range(ch):
            for i in range(cw):
                x = (i + 0.5) / cw
                y = (j + 0.5) / ch
                for scale in lvl_scales:
                    for ar in aspect_ratios:
                        r = math.sqrt(ar)
                        rows.append((x, y, scale * r / max_size, scale / r / max_size))
    return np.asarray(rows, dtype=np.float64).astype(np.float32).reshape(-1, 4)


def make_priors(conv_sizes, scales, aspect_ratios, max_size) -> torch.Tensor:
    return torch.from_numpy(make_priors_np(conv_sizes, scales, aspect_ratios, max_size))


def priors_for_config(cfg, input_h: int = None, input_w: int = None) -> torch.Tensor:
    h = input_h or cfg.input_size
    w = input_w or cfg.input_size
    return make_priors(level_sizes(h, w, cfg.num_downsample), cfg.pred_scales,
                       cfg.aspect_ratios, cfg.max_size)


def priors_metadata(cfg) -> dict:
    sizes = level_sizes(cfg.input_size, cfg.input_size, cfg.num_downsample)
    n = sum(h * w for h, w in sizes) * len(cfg.pred_scales[0]) * len(cfg.aspect_ratios)
    return {
        "conv_sizes": [[h, w] for h, w in sizes],
        "aspect_ratios": [float(a) for a in cfg.aspect_ratios],
        "scales": [[float(s) for s in lvl] for lvl in cfg.pred_scales],
        "max_size": cfg.max_size,
        "num_priors": int(n),
    }
