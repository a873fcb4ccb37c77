"""Reference post-processing: decode, IoU, Fast NMS, crop, masks on hand-computed cases."""
import math

import numpy as np
import pytest
import torch

from objrecon_yolact.postprocess import (crop, decode, detect, fast_nms, final_instances,
                                         jaccard, postprocess, preprocess,
                                         sanitize_coordinates)

torch.set_num_threads(2)


def t(x):
    return torch.tensor(x, dtype=torch.float32)


def test_decode_hand_case():
    priors = t([[0.5, 0.5, 0.2, 0.4], [0.25, 0.75, 0.1, 0.1]])
    loc = t([[1.0, -2.0, 0.0, math.log(2.0) / 0.2], [0.0, 0.0, 0.0, 0.0]])
    b = decode(loc, priors)
    # centre x = 0.5 + 1 * 0.1 * 0.2 = 0.52, y = 0.5 - 2 * 0.1 * 0.4 = 0.42; w = 0.2, h = 0.8
    np.testing.assert_allclose(b[0].numpy(), [0.42, 0.02, 0.62, 0.82], atol=1e-6)
    np.testing.assert_allclose(b[1].numpy(), [0.2, 0.7, 0.3, 0.8], atol=1e-6)


def test_jaccard_hand_case():
    a = t([[0, 0, 2, 2]])
    b = t([[1, 1, 3, 3], [2, 2, 3, 3], [0, 0, 2, 2], [0.5, 0, 1.5, 2]])
    np.testing.assert_allclose(jaccard(a, b).numpy(), [[1 / 7, 0.0, 1.0, 0.5]], atol=1e-6)


def test_fast_nms_suppression_is_by_any_higher_box():
    # A (0.9), B overlaps A (IoU 0.6), C overlaps B (IoU 0.6) but not A, D disjoint.
    boxes = t([[0.0, 0, 1, 1], [0.25, 0, 1.25, 1], [0.5, 0, 1.5, 1], [3, 3, 4, 4]])
    iou = jaccard(boxes, boxes)
    assert float(iou[0, 1]) == pytest.approx(0.6) and float(iou[1, 2]) == pytest.approx(0.6)
    assert float(iou[0, 2]) == pytest.approx(1 / 3)
    scores = t([[0.9, 0.8, 0.7, 0.6]])
    masks = torch.arange(4, dtype=torch.float32).view(4, 1)
    b, m, c, s, cand = fast_nms(boxes, masks, scores, 0.5, 200, 100)
    # traditional NMS would keep C (its only suppressor B is gone); Fast NMS drops it
    assert cand.tolist() == [0, 3]
    np.testing.assert_allclose(s.numpy(), [0.9, 0.6])
    assert c.tolist() == [0, 0] and m.view(-1).tolist() == [0.0, 3.0]


def test_fast_nms_iou_threshold_is_inclusive():
    boxes = t([[0.0, 0, 1, 1], [0.5, 0, 1.5, 1]])          # IoU 1/3
    s = t([[0.9, 0.8]])
    assert fast_nms(boxes, torch.zeros(2, 1), s, 1 / 3 + 1e-6)[4].tolist() == [0, 1]
    assert fast_nms(boxes, torch.zeros(2, 1), s, 1 / 3 - 1e-3)[4].tolist() == [0]


def test_fast_nms_per_class_then_global_order_and_cuts():
    boxes = t([[0.0, 0, 1, 1], [0.1, 0, 1.1, 1], [5, 5, 6, 6]])
    # class 0 prefers box 0, class 1 prefers box 1; each suppresses the other within its class
    scores = t([[0.50, 0.40, 0.10],
                [0.30, 0.60, 0.20]])
    b, m, c, s, cand = fast_nms(boxes, torch.zeros(3, 1), scores, 0.5, 200, 100)
    assert list(zip(c.tolist(), cand.tolist())) == [(1, 1), (0, 0), (1, 2), (0, 2)]
    np.testing.assert_allclose(s.numpy(), [0.6, 0.5, 0.2, 0.1])
    # top_k = 1 per class: only the best of each class survives the first cut
    _, _, c, s, cand = fast_nms(boxes, torch.zeros(3, 1), scores, 0.5, 1, 100)
    assert cand.tolist() == [1, 0] and c.tolist() == [1, 0]
    # max_num_detections = 3
    _, _, c, s, cand = fast_nms(boxes, torch.zeros(3, 1), scores, 0.5, 200, 3)
    assert len(s) == 3 and cand.tolist() == [1, 0, 2]


def test_fast_nms_ties_are_stable():
    boxes = t([[0.0, 0, 1, 1], [0.0, 0, 1, 1], [3, 3, 4, 4]])
    scores = t([[0.5, 0.5, 0.5]])
    assert fast_nms(boxes, torch.zeros(3, 1), scores)[4].tolist() == [0, 2]


def test_detect_thresholds_on_best_foreground_score():
    priors = t([[0.5, 0.5, 0.2, 0.2], [0.2, 0.2, 0.1, 0.1], [0.8, 0.8, 0.1, 0.1]])
    loc = torch.zeros(3, 4)
    conf = t([[0.90, 0.06, 0.04], [0.96, 0.02, 0.02], [0.5, 0.01, 0.49]])
    d = detect(loc, conf, torch.zeros(3, 32), priors, 0.05)
    # prior 1 is no candidate (0.02 <= 0.05); the others keep every class's score, also the
    # ones below the threshold (no second threshold, as official)
    assert d["prior"].tolist() == [2, 0, 0, 2]
    assert d["class"].tolist() == [1, 0, 1, 0]
    np.testing.assert_allclose(d["score"].numpy(), [0.49, 0.06, 0.04, 0.01], atol=1e-7)
    assert detect(loc, t([[1.0, 0.0, 0.0]] * 3), torch.zeros(3, 32), priors) is None


def test_sanitize_and_crop_with_padding():
    x1, x2 = sanitize_coordinates(t([0.5, 0.9]), t([0.2, 1.2]), 10, 1)
    np.testing.assert_allclose(x1.numpy(), [1.0, 8.0])
    np.testing.assert_allclose(x2.numpy(), [6.0, 10.0])
    masks = torch.ones(4, 10, 1)
    out = crop(masks, t([[0.25, 0.3, 0.5, 0.6]]))[:, :, 0]
    # x: [0.25*10-1, 0.5*10+1) = [1.5, 6) -> columns 2..5; y: [1.2-1, 2.4+1) = [0.2, 3.4) -> rows 1..3
    expect = np.zeros((4, 10))
    expect[1:4, 2:6] = 1
    np.testing.assert_array_equal(out.numpy(), expect)


def test_postprocess_masks_scores_and_upsampling():
    hp = wp = 4
    proto = torch.zeros(hp, wp, 2)
    proto[:, :2, 0] = 10.0                 # prototype 0: left half high, right half low
    proto[:, 2:, 0] = -10.0
    proto[:, :, 1] = 1.0
    det = {"box": t([[0.0, 0.0, 1.0, 1.0], [0.0, 0.0, 0.25, 0.25]]),
           "mask": t([[1.0, 0.0], [0.0, -1.0]]), "class": torch.tensor([1, 0]),
           "score": t([0.8, 0.6]), "prior": torch.tensor([5, 7])}
    iou = t([[0.1, 0.5], [0.25, 0.9]])
    d = postprocess(det, proto, 8, 8, lambda m: iou[: m.shape[0]])
    np.testing.assert_allclose(d.mask_scores.numpy(), [0.8 * 0.5, 0.6 * 0.25], atol=1e-7)
    # detection 0: sigmoid(10) on the left two proto columns, sigmoid(-10) on the right: > 0.5
    # is exactly the left half of the 8x8 frame
    full = d.masks[0].numpy()
    assert full[:, :4].all() and not full[:, 4:].any()
    # detection 1: sigmoid(-1) < 0.5 everywhere -> empty, dropped in step 6
    assert not d.masks[1].any()
    np.testing.assert_allclose(d.boxes_px[1].numpy(), [0, 0, 2, 2])
    inst = final_instances(d, ["a", "b"], [7, 9])
    assert len(inst) == 1 and inst[0].class_id == 9 and inst[0].class_name == "b"
    assert inst[0].box == [0, 0, 4, 8]


def test_preprocess_bgr_normalised():
    rgb = np.zeros((2, 2, 3), np.uint8)
    rgb[..., 0] = 200                       # R
    rgb[..., 2] = 10                        # B
    x = preprocess(rgb, 4, 4, (1.0, 2.0, 3.0), (2.0, 2.0, 2.0))
    assert x.shape == (1, 3, 4, 4)
    np.testing.assert_allclose(x[0, :, 0, 0].numpy(), [(10 - 1) / 2, (0 - 2) / 2, (200 - 3) / 2])
