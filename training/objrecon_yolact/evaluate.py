"""Validation on held-out frames: predictions through the post-processing of docs/yolact.md and
the issue-7 metrics.

Metrics (over all frames of the validation set; GT = instances with >= 50 visible pixels):
  mean_iou   mean over GT objects of the best mask IoU with any prediction (score >= threshold;
             0 when there is none)
  class_acc  share of matched GT objects (best IoU >= 0.5) whose best prediction has their class
  precision  share of predictions (score >= threshold) whose mask matches a GT object at IoU >= 0.5
  ap50       mask AP at IoU 0.5 (all predictions, greedy by score per class, 101-point
             interpolation as COCO), mean over the classes present in the GT
  combined   mean of the four (the model-selection criterion of best.pt)
"""
import os

os.environ.setdefault('OMP_WAIT_POLICY', 'PASSIVE')   # before torch loads OpenMP (see train.py)

import numpy as np  # noqa: E402
import torch  # noqa: E402

from . import box_utils  # noqa: E402


# ---------------------------------------------------------------------------------------------
# predictions
# ---------------------------------------------------------------------------------------------
def predict(model, rgb):
    """Detections of one full RGB frame through the reference post-processing
    (postprocess.run_model: resize, eval forward, Detect, Fast NMS, mask re-scoring, up-sampling).
    Returns [{class_id (objrecon id), score (mask score), mask (bool [H, W])}]."""
    from . import postprocess
    _, inst, _ = postprocess.run_model(model, rgb, score_threshold=0.0)
    return [{'class_id': int(i.class_id), 'score': float(i.score), 'mask': i.mask} for i in inst]


# ---------------------------------------------------------------------------------------------
# metrics
# ---------------------------------------------------------------------------------------------
def average_precision(tp, scores, num_gt):
    """COCO-style 101-point interpolated AP from per-detection TP flags and scores."""
    if num_gt == 0:
        return None
    if len(tp) == 0:
        return 0.0
    order = np.argsort(-np.asarray(scores), kind='stable')
    tp = np.asarray(tp, np.float64)[order]
    ctp = np.cumsum(tp)
    cfp = np.cumsum(1 - tp)
    rec = ctp / num_gt
    prec = ctp / np.maximum(ctp + cfp, 1e-12)
    for i in range(len(prec) - 2, -1, -1):       # monotone envelope
        prec[i] = max(prec[i], prec[i + 1])
    ap = 0.0
    for r in np.linspace(0, 1, 101):
        i = np.searchsorted(rec, r, side='left')
        ap += prec[i] if i < len(prec) else 0.0
    return ap / 101


def frame_ious(frames):
    """The GT x prediction mask-IoU matrix of each frame (for reuse across thresholds)."""
    out = []
    for gt_cls, gt_masks, preds in frames:
        if preds and len(gt_cls):
            pm = np.stack([p['mask'] for p in preds])
            out.append(box_utils.mask_iou_matrix(torch.from_numpy(gt_masks), torch.from_numpy(pm)).numpy())
        else:
            out.append(np.zeros((len(gt_cls), len(preds))))
    return out


SWEEP = (0.01, 0.02, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5)


def sweep_thresholds(frames, thresholds=SWEEP, ious=None):
    """compute_metrics at each score threshold; returns (list of metric dicts, best one by
    `combined`). AP50 does not depend on the threshold."""
    ious = ious if ious is not None else frame_ious(frames)
    res = [compute_metrics(frames, t, ious) for t in thresholds]
    for t, m in zip(thresholds, res):
        m['score_threshold'] = t
    return res, max(res, key=lambda m: m['combined'])


def compute_metrics(frames, score_threshold=0.3, ious=None):
    """frames: list of (gt_classes [n] (1-based ids), gt_masks [n, H, W] bool,
    predictions [{class_id (1-based), score, mask}]). Returns the metric dict."""
    ious = ious if ious is not None else frame_ious(frames)
    ious_best, cls_hits, cls_total = [], 0, 0
    pred_tp, pred_total = 0, 0
    per_class = {}                        # class -> (list tp, list scores, num_gt)
    cls_iou, cls_pred = {}, {}            # gt class -> best IoUs, classes of matched predictions
    for (gt_cls, gt_masks, preds), iou in zip(frames, ious):
        gt_cls = list(gt_cls)
        for c in gt_cls:
            per_class.setdefault(c, [[], [], 0])[2] += 1
        conf_ok = np.array([p['score'] >= score_threshold for p in preds], bool)
        # mean IoU and class accuracy (confident predictions)
        for g in range(len(gt_cls)):
            row = np.where(conf_ok, iou[g], -1.0) if len(preds) else np.zeros(0)
            best = 0.0
            if len(row) and row.max() >= 0:
                j = int(row.argmax())
                best = float(row[j])
                if row[j] >= 0.5:
                    cls_total += 1
                    cls_hits += int(preds[j]['class_id'] == gt_cls[g])
                    cls_pred.setdefault(gt_cls[g], []).append(preds[j]['class_id'])
            ious_best.append(best)
            cls_iou.setdefault(gt_cls[g], []).append(best)
        # precision
        for j in range(len(preds)):
            if conf_ok[j]:
                pred_total += 1
                pred_tp += int(len(gt_cls) > 0 and iou[:, j].max() >= 0.5)
        # AP50: greedy by score within each class
        order = sorted(range(len(preds)), key=lambda j: -preds[j]['score'])
        used = set()
        for j in order:
            c = preds[j]['class_id']
            best_g, best_iou = -1, 0.5
            for g in range(len(gt_cls)):
                if gt_cls[g] == c and g not in used and iou[g, j] >= best_iou:
                    best_g, best_iou = g, iou[g, j]
            tp = best_g >= 0
            if tp:
                used.add(best_g)
            e = per_class.setdefault(c, [[], [], 0])
            e[0].append(int(tp))
            e[1].append(preds[j]['score'])
    ap_of = {c: average_precision(tp, sc, n) for c, (tp, sc, n) in per_class.items()}
    aps = [a for a in ap_of.values() if a is not None]
    detail = {}
    for c in sorted(cls_iou):
        got = cls_pred.get(c, [])
        wrong = [p for p in got if p != c]
        detail[str(c)] = {'n_gt': len(cls_iou[c]), 'mean_iou': float(np.mean(cls_iou[c])),
                          'ap50': ap_of.get(c), 'matched': len(got),
                          'class_acc': (len(got) - len(wrong)) / len(got) if got else None,
                          'confused_with': max(set(wrong), key=wrong.count) if wrong else None}
    m = {
        'mean_iou': float(np.mean(ious_best)) if ious_best else 0.0,
        'class_acc': cls_hits / cls_total if cls_total else 0.0,
        'precision': pred_tp / pred_total if pred_total else 0.0,
        'ap50': float(np.mean(aps)) if aps else 0.0,
        'num_gt': len(ious_best), 'num_matched': cls_total, 'num_pred': pred_total,
    }
    m['combined'] = (m['mean_iou'] + m['class_acc'] + m['precision'] + m['ap50']) / 4
    m['per_class'] = detail
    return m


def evaluate(model, valset, score_threshold=0.3, sweep=SWEEP):
    """Metrics of model on a data.ValSet (full frames + full-resolution ground truth) at
    score_threshold, plus `best`: the metrics at the threshold of `sweep` with the highest
    `combined` (threshold-free model selection while scores are still low early in training,
    and a suggestion for the runtime's --score-threshold)."""
    frames = []
    was = model.training
    for it in valset.items:
        preds = predict(model, it['rgb'])
        frames.append((it['gt_classes'], it['gt_masks'], preds))
    model.train(was)
    ious = frame_ious(frames)
    m = compute_metrics(frames, score_threshold, ious)
    if sweep:
        res, best = sweep_thresholds(frames, sweep, ious)
        m['best'] = best                     # with its own per_class block
        m['sweep'] = [{k: round(v, 4) if isinstance(v, float) else v for k, v in r.items()
                       if k in ('score_threshold', 'mean_iou', 'class_acc', 'precision', 'combined')}
                      for r in res]
    return m


def main(argv=None):
    """Evaluate a checkpoint on whole scenes:
    /usr/bin/python3 -m objrecon_yolact.evaluate --checkpoint CKPT_DIR/best.pt \
        --real ../../shared/data/ycbv --scenes 0002 [--frames 0] [--score-threshold 0.3] [--json OUT]"""
    import argparse
    import json
    import time
    from . import data
    ap = argparse.ArgumentParser(prog='objrecon_yolact.evaluate', description=main.__doc__.split('\n')[0])
    ap.add_argument('--checkpoint', required=True)
    ap.add_argument('--real', required=True, help='root of the scenes')
    ap.add_argument('--scenes', nargs='+', default=['0002'])
    ap.add_argument('--frames', type=int, default=0, help='evenly spaced frames per scene (0 = all)')
    ap.add_argument('--score-threshold', type=float, default=0.3)
    ap.add_argument('--threads', type=int, default=2)
    ap.add_argument('--json', default=None)
    a = ap.parse_args(argv)
    torch.set_num_threads(a.threads)
    from .export import load_checkpoint
    net = load_checkpoint(a.checkpoint)
    out = {}
    for sc in a.scenes:
        vs = data.ValSet([os.path.join(a.real, sc)], a.frames)
        t = time.time()
        m = evaluate(net, vs, a.score_threshold)
        m['seconds_per_frame'] = (time.time() - t) / max(1, len(vs))
        m['frames'] = len(vs)
        out[sc] = m
        print(f'{sc}: {len(vs)} frames, mIoU {m["mean_iou"]:.3f} class_acc {m["class_acc"]:.3f} '
              f'precision {m["precision"]:.3f} AP50 {m["ap50"]:.3f} '
              f'({m["num_gt"]} GT, {m["num_pred"]} predictions >= {a.score_threshold})', flush=True)
        b = m['best']
        print(f'{sc}: best threshold {b["score_threshold"]}: mIoU {b["mean_iou"]:.3f} '
              f'class_acc {b["class_acc"]:.3f} precision {b["precision"]:.3f}', flush=True)
    if a.json:
        with open(a.json, 'w') as f:
            json.dump(out, f, indent=1)
    return out


if __name__ == '__main__':
    main()
