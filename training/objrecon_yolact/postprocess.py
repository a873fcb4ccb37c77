"""Reference post-processing (docs/yolact.md "Post-processing"), as the official Detect + postprocess.

All arithmetic is float32 torch, the same steps the C++ side implements:

    decode (variances 0.1, 0.2) -> candidates (best foreground score > conf_thresh)
    -> Fast NMS per class (top_k by that class's score, IoU upper triangle, column max <= nms_thresh)
    -> all classes by score, top max_num_detections
    -> sigmoid(P C^T) at prototype resolution, crop (official crop, padding 1 proto pixel)
    -> mask IoU for the detected class, mask score = box score * IoU (rescore_mask)
    -> bilinear up-sampling to the frame (half-pixel centres), > 0.5.

Sorting is stable and descending: ties keep the lower index first (prior index within a class,
class-major order across classes).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional

import numpy as np
import torch
import torch.nn.functional as F

VARIANCES = (0.1, 0.2)


def decode(loc: torch.Tensor, priors: torch.Tensor) -> torch.Tensor:
    """loc [N, 4], priors [N, 4] (cx, cy, w, h) -> boxes [N, 4] (x1, y1, x2, y2), normalised."""
    cxcy = priors[:, :2] + loc[:, :2] * VARIANCES[0] * priors[:, 2:]
    wh = priors[:, 2:] * torch.exp(loc[:, 2:] * VARIANCES[1])
    x1y1 = cxcy - wh / 2
    x2y2 = wh + x1y1          # official: boxes[:, 2:] += boxes[:, :2] after the shift
    return torch.cat([x1y1, x2y2], 1)


def jaccard(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Pairwise IoU; a [..., A, 4], b [..., B, 4] -> [..., A, B] (official formula)."""
    max_xy = torch.min(a[..., :, None, 2:], b[..., None, :, 2:])
    min_xy = torch.max(a[..., :, None, :2], b[..., None, :, :2])
    inter = torch.clamp(max_xy - min_xy, min=0).prod(-1)
    area_a = ((a[..., 2] - a[..., 0]) * (a[..., 3] - a[..., 1]))[..., :, None]
    area_b = ((b[..., 2] - b[..., 0]) * (b[..., 3] - b[..., 1]))[..., None, :]
    return inter / (area_a + area_b - inter)


def _sort_desc(x: torch.Tensor, dim: int = -1):
    return torch.sort(x, dim=dim, descending=True, stable=True)


def fast_nms(boxes: torch.Tensor, masks: torch.Tensor, scores: torch.Tensor,
             iou_threshold: float = 0.5, top_k: int = 200, max_num_detections: int = 100):
    """Official Detect.fast_nms.

    boxes [K, 4], masks [K, D] (coefficients), scores [C-1, K] (foreground classes).
    Returns boxes [M, 4], masks [M, D], classes [M] (0-based foreground index), scores [M],
    and the candidate index [M] of each kept detection.
    """
    s, idx = _sort_desc(scores, 1)
    idx = idx[:, :top_k].contiguous()
    s = s[:, :top_k]
    nc, nd = idx.shape
    b = boxes[idx.reshape(-1)].reshape(nc, nd, 4)
    iou = jaccard(b, b).triu(diagonal=1)
    iou_max = iou.max(dim=1).values if nd > 0 else torch.zeros(nc, 0)
    keep = iou_max <= iou_threshold
    classes = torch.arange(nc)[:, None].expand_as(keep)[keep]
    cand = idx[keep]
    s = s[keep]
    s, order = _sort_desc(s, 0)
    order = order[:max_num_detections]
    s = s[:max_num_detections]
    cand = cand[order]
    return boxes[cand], masks[cand], classes[order], s, cand


def detect(loc: torch.Tensor, conf: torch.Tensor, mask: torch.Tensor, priors: torch.Tensor,
           conf_thresh: float = 0.05, nms_thresh: float = 0.5, top_k: int = 200,
           max_num_detections: int = 100) -> Optional[Dict[str, torch.Tensor]]:
    """One image: loc [N, 4], conf [N, C] (softmax), mask [N, D]. None when no candidate."""
    boxes = decode(loc, priors)
    cur = conf[:, 1:].t()                       # [C-1, N]
    best = cur.max(dim=0).values
    keep = best > conf_thresh
    if int(keep.sum()) == 0:
        return None
    prior_idx = torch.nonzero(keep).flatten()
    b, m, c, s, cand = fast_nms(boxes[keep], mask[keep], cur[:, keep], nms_thresh, top_k,
                                max_num_detections)
    return {"box": b, "mask": m, "class": c, "score": s, "prior": prior_idx[cand]}


def sanitize_coordinates(x1: torch.Tensor, x2: torch.Tensor, size: int, padding: float = 0):
    """Official (cast=False): scale to pixels, order, pad and clamp to [0, size]."""
    x1 = x1 * size
    x2 = x2 * size
    lo = torch.min(x1, x2)
    hi = torch.max(x1, x2)
    return torch.clamp(lo - padding, min=0), torch.clamp(hi + padding, max=size)


def crop(masks: torch.Tensor, boxes: torch.Tensor, padding: int = 1) -> torch.Tensor:
    """masks [h, w, n], boxes [n, 4] normalised: zero outside [x1, x2) x [y1, y2) in proto
    pixels, where x1 = clamp(min*w - padding, 0), x2 = clamp(max*w + padding, w) (floats)."""
    h, w, n = masks.shape
    x1, x2 = sanitize_coordinates(boxes[:, 0], boxes[:, 2], w, padding)
    y1, y2 = sanitize_coordinates(boxes[:, 1], boxes[:, 3], h, padding)
    cols = torch.arange(w, dtype=x1.dtype).view(1, -1, 1)
    rows = torch.arange(h, dtype=x1.dtype).view(-1, 1, 1)
    keep = ((cols >= x1.view(1, 1, -1)) & (cols < x2.view(1, 1, -1)) &
            (rows >= y1.view(1, 1, -1)) & (rows < y2.view(1, 1, -1)))
    return masks * keep.to(masks.dtype)


@dataclass
class Detections:
    classes: torch.Tensor          # [D] 0-based foreground index (conf index - 1)
    box_scores: torch.Tensor       # [D]
    mask_scores: torch.Tensor      # [D] box score * predicted mask IoU (or box score)
    boxes_norm: torch.Tensor       # [D, 4] decoded, normalised (x1, y1, x2, y2)
    boxes_px: torch.Tensor         # [D, 4] boxes_norm * (w, h, w, h), before sanitising
    boxes_sanitized: torch.Tensor  # [D, 4] official sanitize_coordinates (floats)
    masks: torch.Tensor            # [D, h, w] bool, full resolution
    proto_masks: torch.Tensor      # [D, Hp, Wp] cropped sigmoid masks (mask-IoU net input)
    maskiou: torch.Tensor          # [D] predicted IoU of the detected class (1 if not rescoring)
    coeffs: torch.Tensor           # [D, 32]
    prior_index: torch.Tensor      # [D] index of the prior each detection came from

    def __len__(self):
        return int(self.classes.numel())


def postprocess(det: Optional[Dict[str, torch.Tensor]], proto: torch.Tensor, w: int, h: int,
                maskiou_fn: Optional[Callable[[torch.Tensor], torch.Tensor]] = None,
                rescore_mask: bool = True) -> Detections:
    """Official postprocess (crop_masks=True, score_threshold=0) for one image.

    proto [Hp, Wp, D]; maskiou_fn(masks [M, 1, Hp, Wp]) -> [M, C-1] (e.g. net.maskiou_net).
    """
    hp, wp = int(proto.shape[0]), int(proto.shape[1])
    if det is None or det["score"].numel() == 0:
        z = torch.zeros(0)
        return Detections(z.long(), z, z, z.view(0, 4), z.view(0, 4), z.view(0, 4),
                          torch.zeros(0, h, w, dtype=torch.bool), torch.zeros(0, hp, wp), z,
                          torch.zeros(0, proto.shape[2]), z.long())
    boxes = det["box"]
    classes = det["class"]
    scores = det["score"]
    m = torch.sigmoid(proto @ det["mask"].t())          # [Hp, Wp, D]
    m = crop(m, boxes).permute(2, 0, 1).contiguous()      # [D, Hp, Wp]
    if maskiou_fn is not None and rescore_mask:
        with torch.no_grad():
            iou = maskiou_fn(m.unsqueeze(1))
        iou = torch.gather(iou, 1, classes.view(-1, 1)).view(-1)
        mask_scores = scores * iou
    else:
        iou = torch.ones_like(scores)
        mask_scores = scores.clone()
    up = F.interpolate(m.unsqueeze(0), (h, w), mode="bilinear", align_corners=False)[0]
    full = up > 0.5
    scale = torch.tensor([w, h, w, h], dtype=boxes.dtype)
    x1, x2 = sanitize_coordinates(boxes[:, 0], boxes[:, 2], w)
    y1, y2 = sanitize_coordinates(boxes[:, 1], boxes[:, 3], h)
    return Detections(classes, scores, mask_scores, boxes, boxes * scale,
                      torch.stack([x1, y1, x2, y2], 1), full, m, iou, det["mask"], det["prior"])


def tight_box(mask: np.ndarray):
    """[x0, y0, x1, y1] (x1, y1 exclusive) of a boolean mask, None when empty."""
    ys, xs = np.nonzero(mask)
    if ys.size == 0:
        return None
    return [int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1]


@dataclass
class Instance:
    class_index: int      # conf index (1..C-1)
    class_id: int
    class_name: str
    box_score: float
    score: float          # mask score
    mask: np.ndarray      # [h, w] bool
    box: List[int]        # tight box of the mask


def final_instances(d: Detections, class_names, class_ids, score_threshold: float = 0.0):
    """Step 6: drop mask score < score_threshold and empty masks; decreasing mask score
    (stable: ties keep the Fast NMS order)."""
    order = np.argsort(-d.mask_scores.numpy(), kind="stable")
    out = []
    for i in order:
        s = float(d.mask_scores[i])
        if s < score_threshold:
            continue
        mk = d.masks[i].numpy()
        tb = tight_box(mk)
        if tb is None:
            continue
        c = int(d.classes[i])
        out.append(Instance(c + 1, int(class_ids[c]), class_names[c], float(d.box_scores[i]), s,
                            mk, tb))
    return out


# ----------------------------------------------------------------------------- whole pipeline

def preprocess(rgb: np.ndarray, width: int, height: int, mean_bgr, std_bgr) -> torch.Tensor:
    """RGB uint8 [h, w, 3] -> [1, 3, height, width] float32: bilinear resize (half-pixel
    centres, no antialias; F.interpolate align_corners=False), RGB -> BGR, (x - mean) / std."""
    x = torch.from_numpy(np.ascontiguousarray(rgb)).float().permute(2, 0, 1)[None]
    x = F.interpolate(x, (height, width), mode="bilinear", align_corners=False)
    x = x[:, [2, 1, 0]]
    mean = torch.tensor(mean_bgr, dtype=torch.float32).view(1, 3, 1, 1)
    std = torch.tensor(std_bgr, dtype=torch.float32).view(1, 3, 1, 1)
    return ((x - mean) / std).contiguous()


def run_model(net, rgb: np.ndarray, score_threshold: float = 0.0):
    """Eval forward + post-processing of one RGB frame with a Yolact module.
    Returns (Detections, final instances, raw outputs dict)."""
    cfg = net.cfg
    h, w = rgb.shape[:2]
    x = preprocess(rgb, cfg.input_size, cfg.input_size, cfg.mean_bgr, cfg.std_bgr)
    was = net.training
    net.eval()
    with torch.no_grad():
        out = net(x)
        det = detect(out["loc"][0], out["conf"][0], out["mask"][0], out["priors"],
                     cfg.conf_thresh, cfg.nms_thresh, cfg.nms_top_k, cfg.max_num_detections)
        d = postprocess(det, out["proto"][0], w, h, net.maskiou_net, cfg.rescore_mask)
    net.train(was)
    inst = final_instances(d, cfg.class_names, cfg.class_ids, score_threshold)
    return d, inst, dict(out, input=x)
