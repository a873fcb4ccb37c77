"""Box helpers for training: prior matching, offset encoding/decoding, IoUs, mask cropping.

Conventions (as the official YOLACT): boxes are normalised to [0, 1] of the network input;
"point form" is (x1, y1, x2, y2), "centre-size" is (cx, cy, w, h). Priors are centre-size.
"""
import torch

VARIANCES = (0.1, 0.2)


def point_form(boxes):
    """centre-size [N, 4] -> corners [N, 4]."""
    half = boxes[:, 2:] / 2
    return torch.cat((boxes[:, :2] - half, boxes[:, :2] + half), dim=1)


def center_size(boxes):
    """corners [N, 4] -> centre-size [N, 4]."""
    return torch.cat(((boxes[:, :2] + boxes[:, 2:]) / 2, boxes[:, 2:] - boxes[:, :2]), dim=1)


def box_area(boxes):
    return (boxes[:, 2] - boxes[:, 0]).clamp(min=0) * (boxes[:, 3] - boxes[:, 1]).clamp(min=0)


def intersection(a, b):
    """Pairwise intersection areas of corner boxes a [A, 4] and b [B, 4] -> [A, B]."""
    lo = torch.max(a[:, None, :2], b[None, :, :2])
    hi = torch.min(a[:, None, 2:], b[None, :, 2:])
    wh = (hi - lo).clamp(min=0)
    return wh[..., 0] * wh[..., 1]


def jaccard(a, b, iscrowd=False):
    """Pairwise IoU [A, B] of corner boxes. With iscrowd, intersection over the area of a."""
    inter = intersection(a, b)
    area_a = box_area(a)[:, None]
    if iscrowd:
        return inter / area_a.clamp(min=1e-12)
    union = area_a + box_area(b)[None, :] - inter
    return inter / union.clamp(min=1e-12)


def encode(matched, priors, variances=VARIANCES):
    """Regression targets for corner boxes `matched` [N, 4] w.r.t. centre-size priors [N, 4]:
    ((c_gt - c_p) / (v0 * wh_p), log(wh_gt / wh_p) / v1)."""
    gt = center_size(matched)
    cxcy = (gt[:, :2] - priors[:, :2]) / (variances[0] * priors[:, 2:])
    wh = torch.log(gt[:, 2:] / priors[:, 2:]) / variances[1]
    return torch.cat((cxcy, wh), dim=1)


def decode(loc, priors, variances=VARIANCES):
    """Inverse of encode: offsets [N, 4] + centre-size priors -> corner boxes [N, 4]."""
    cxcy = priors[:, :2] + loc[:, :2] * variances[0] * priors[:, 2:]
    wh = priors[:, 2:] * torch.exp(loc[:, 2:] * variances[1])
    return torch.cat((cxcy - wh / 2, cxcy + wh / 2), dim=1)


def match(truths, labels, priors, pos_thresh=0.5, neg_thresh=0.4, crowd_boxes=None,
          crowd_thresh=0.7, variances=VARIANCES):
    """Assign ground truth to priors, as the official YOLACT `match`.

    truths [G, 4] corner boxes, labels [G] 0-based class indices, priors [P, 4] centre-size.
    Every ground-truth box first claims its best prior (greedily, highest overlap first, one
    prior per box); every other prior takes its best box. IoU >= pos_thresh: positive
    (conf = label + 1); neg_thresh <= IoU < pos_thresh: neutral (-1); below: background (0).
    Non-positive priors covered by a crowd box (intersection / prior area > crowd_thresh) are
    neutral.  Returns loc_t [P, 4] (encoded), conf_t [P] (long), idx_t [P] (matched box index).
    """
    num_priors = priors.size(0)
    if truths.numel() == 0:
        loc_t = torch.zeros(num_priors, 4, dtype=priors.dtype)
        conf_t = torch.zeros(num_priors, dtype=torch.long)
        idx_t = torch.zeros(num_priors, dtype=torch.long)
        if crowd_boxes is not None and crowd_boxes.numel() > 0:
            cover = jaccard(point_form(priors), crowd_boxes, iscrowd=True).max(dim=1)[0]
            conf_t[cover > crowd_thresh] = -1
        return loc_t, conf_t, idx_t

    prior_boxes = point_form(priors)
    overlaps = jaccard(truths, prior_boxes)                    # [G, P]
    best_truth_overlap, best_truth_idx = overlaps.max(dim=0)   # per prior
    ov = overlaps.clone()
    for _ in range(ov.size(0)):
        best_prior_overlap, best_prior_idx = ov.max(dim=1)     # per gt
        j = int(best_prior_overlap.argmax())
        i = int(best_prior_idx[j])
        ov[:, i] = -1
        ov[j, :] = -1
        best_truth_overlap[i] = 2.0
        best_truth_idx[i] = j

    conf_t = labels[best_truth_idx].long() + 1
    conf_t[best_truth_overlap < pos_thresh] = -1
    conf_t[best_truth_overlap < neg_thresh] = 0
    if crowd_boxes is not None and crowd_boxes.numel() > 0 and crowd_thresh < 1:
        cover = jaccard(prior_boxes, crowd_boxes, iscrowd=True).max(dim=1)[0]
        conf_t[(conf_t <= 0) & (cover > crowd_thresh)] = -1
    loc_t = encode(truths[best_truth_idx], priors, variances)
    return loc_t, conf_t, best_truth_idx


def sanitize_coordinates(x1, x2, size, padding=0):
    """Relative coordinates -> ordered absolute ones in [0, size], widened by padding."""
    x1 = x1 * size
    x2 = x2 * size
    lo = torch.min(x1, x2)
    hi = torch.max(x1, x2)
    return (lo - padding).clamp(min=0), (hi + padding).clamp(max=size)


def crop(masks, boxes, padding=1):
    """Zero masks [h, w, n] outside their relative corner boxes [n, 4] (padded by `padding`
    pixels), as the official `crop`."""
    h, w, n = masks.shape
    x1, x2 = sanitize_coordinates(boxes[:, 0], boxes[:, 2], w, padding)
    y1, y2 = sanitize_coordinates(boxes[:, 1], boxes[:, 3], h, padding)
    cols = torch.arange(w, dtype=x1.dtype).view(1, -1, 1)
    rows = torch.arange(h, dtype=x1.dtype).view(-1, 1, 1)
    keep = ((cols >= x1.view(1, 1, -1)) & (cols < x2.view(1, 1, -1))
            & (rows >= y1.view(1, 1, -1)) & (rows < y2.view(1, 1, -1)))
    return masks * keep.to(masks.dtype)


def elemwise_mask_iou(a, b):
    """IoU of masks [h, w, n] and [h, w, n], element-wise along n -> [n]."""
    inter = (a * b).sum(dim=(0, 1))
    union = a.sum(dim=(0, 1)) + b.sum(dim=(0, 1)) - inter
    return (inter / union.clamp(min=0.1)).clamp(max=1)


def mask_iou_matrix(a, b):
    """Pairwise IoU of binary masks a [A, ...] and b [B, ...] (numpy or torch) -> [A, B]."""
    a = torch.as_tensor(a).reshape(len(a), -1).float()
    b = torch.as_tensor(b).reshape(len(b), -1).float()
    inter = a @ b.t()
    union = a.sum(1)[:, None] + b.sum(1)[None, :] - inter
    return inter / union.clamp(min=1e-9)
