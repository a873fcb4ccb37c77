"""The stages one by one: segment, vjtr and bcc_drop compose to reconstruct; analytic BCC-Drop cases."""

import numpy as np
import pytest

import objrecon


def test_ground_truth_segment_is_the_label_image(scene):
    src = scene("0002")
    frame = src[0]
    inst = objrecon.segment(frame, segmenter="ground-truth", class_names=src.class_names)
    labels = sorted(set(np.unique(frame.gt_label)) - {0})
    assert [i.class_id for i in inst] == labels
    for i in inst:
        np.testing.assert_array_equal(i.mask, frame.gt_label == i.class_id)
        assert i.class_name == src.class_names[i.class_id] and i.score == 1.0
        v, u = np.nonzero(i.mask)
        assert i.box == (u.min(), v.min(), u.max() + 1, v.max() + 1)


def test_geometric_segmenter_object_equals_by_name(scene):
    frame = scene("0000")[0]
    by_name = objrecon.segment(frame, segmenter="geometric", crease_deg=40.0)
    seg = objrecon.GeometricSegmenter(crease_deg=40.0)
    assert seg.name == "geometric" and seg.params.crease_deg == 40.0
    by_object = seg.segment(frame)
    assert len(by_name) == len(by_object) >= 3
    for a, b in zip(by_name, by_object):
        np.testing.assert_array_equal(a.mask, b.mask)


def test_vjtr_then_bcc_drop_is_reconstruct(scene):
    """reconstruct = VJTR then BCC-Drop per instance (non-overlapping GT masks keep their pixels)."""
    src = scene("0001")
    frame = src[3]
    inst = objrecon.segment(frame, segmenter="ground-truth", class_names=src.class_names)
    r = objrecon.reconstruct(frame, masks=inst, bcc={"mode": "paper"})
    assert len(r.objects) == len(inst) == 4
    for k, (i, o) in enumerate(zip(inst, r.objects)):
        v = objrecon.vjtr(frame, i, instance_id=k + 1)
        assert (v.w, v.k, v.recovered, v.repaired) == (o.w, o.k, o.recovered, o.repaired)
        assert v.source.shape == (len(v.points),) and set(np.unique(v.source)) <= {0, 1, 2}
        b = objrecon.bcc_drop(v.points, mode="paper")
        assert b.keep.dtype == bool and b.kept == int(b.keep.sum())
        np.testing.assert_array_equal(v.points[b.keep], o.points)
        np.testing.assert_array_equal(v.points[~b.keep], o.dropped)
        assert b.dc == pytest.approx(o.dc) and b.radius == pytest.approx(o.radius)
        np.testing.assert_allclose(b.centroid, v.points["xyz"].astype(np.float64).mean(axis=0), atol=1e-6)


def test_masks_as_arrays_carry_labels(scene):
    src = scene("0002")
    frame = src[0]
    ids = [5, 7]
    masks = np.stack([frame.gt_label == c for c in ids])
    r = objrecon.reconstruct(frame, masks=masks, class_ids=ids, class_names=["mustard", "pudding"], scores=[0.9, 0.8])
    assert [(o.id, o.class_id, o.class_name) for o in r.objects] == [(1, 5, "mustard"), (2, 7, "pudding")]
    assert r.objects[0].score == pytest.approx(0.9)
    assert set(r.point_class_names()) == {"mustard", "pudding"}
    matches, unmatched = objrecon.match_instances(r.instances, frame.gt_label, gt_classes=ids)
    assert unmatched == 0 and [(c, p) for c, p, _ in matches] == [(5, 1), (7, 2)]
    assert all(iou == pytest.approx(1.0) for _, _, iou in matches)


def test_bcc_drop_analytic():
    """A dense 1 cm ball and four points 0.5 m away: the default (cluster) mode drops exactly the four."""
    rng = np.random.default_rng(1)
    ball = rng.normal(scale=0.01, size=(400, 3)).astype(np.float32) + [0, 0, 1]
    far = np.array([[0.5, 0, 1], [-0.5, 0, 1], [0, 0.5, 1], [0, -0.5, 1]], np.float32)
    pts = np.vstack([ball, far])
    b = objrecon.bcc_drop(pts)
    np.testing.assert_array_equal(b.keep, [True] * 400 + [False] * 4)
    assert b.kept == 400 and b.dc > 0
    assert objrecon.bcc_drop(pts, mode="none").kept == 404
    assert objrecon.bcc_drop(pts[:5]).kept == 5  # fewer than min_points: kept whole
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        objrecon.bcc_drop(pts[:, :2])


def test_iterating_a_source(scene):
    src = scene("0000")
    ids = [f.id for f in src]
    assert len(ids) == len(src) == 20 and ids[0] == "000001"
    assert [f.id for f in src][:2] == ids[:2]  # iterating again starts from the first frame
    assert src[-1].id == ids[-1]
    with pytest.raises(IndexError):
        src[20]
    f = src[0]
    assert f.gt_poses and f.gt_poses[0][1].shape == (4, 4)
