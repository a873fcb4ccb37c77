"""Scene discovery and split, the decoded-frame cache, targets, and the augmentations
(copy-paste occlusion, minimum area, determinism)."""
import os
os.environ.setdefault('OMP_WAIT_POLICY', 'PASSIVE')  # idle OpenMP threads sleep (shared cores)
import sys

import cv2
import numpy as np
import pytest
import torch

sys.path.insert(0, os.path.join(os.path.dirname(__file__), '..'))
from objrecon_yolact import augment, data  # noqa: E402

REAL = os.path.join(os.path.dirname(__file__), '..', '..', '..', 'shared', 'data', 'ycbv')


def make_scene(path, frames=3, size=(96, 128), seed=0, tiny=True):
    """A YCB-Video-layout scene of coloured rectangles: class c is a rectangle of colour c;
    with tiny, class 9 covers 20 px (below the 50 px minimum)."""
    os.makedirs(path, exist_ok=True)
    rng = np.random.default_rng(seed)
    h, w = size
    for f in range(1, frames + 1):
        img = np.full((h, w, 3), 90, np.uint8)
        lab = np.zeros((h, w), np.uint8)
        for c in (3, 5, 7):
            x0, y0 = int(rng.integers(0, w // 2)), int(rng.integers(0, h // 2))
            x1, y1 = x0 + int(rng.integers(20, w // 2)), y0 + int(rng.integers(20, h // 2))
            lab[y0:y1, x0:x1] = c
            img[y0:y1, x0:x1] = (30 * c, 255 - 30 * c, 20 * c)
        if tiny:
            lab[0:4, 0:5] = 9
        fid = f'{f:06d}'
        cv2.imwrite(os.path.join(path, fid + '-color.png'), img[..., ::-1])
        cv2.imwrite(os.path.join(path, fid + '-label.png'), lab)
        open(os.path.join(path, fid + '-meta.mat'), 'wb').close()
    return path


@pytest.fixture
def root(tmp_path):
    r = tmp_path / 'ycbv'
    for i, s in enumerate(('0000', '0001', '0002')):
        make_scene(str(r / s), seed=i)
    os.makedirs(r / 'models' / '002_master_chef_can')
    os.makedirs(r / 'models' / '003_cracker_box')
    return str(r)


# ------------------------------------------------------------------------------- split
def test_split_holds_out_scene(root):
    train, held = data.split_real_scenes(root, ['0002'])
    assert [os.path.basename(s) for s in train] == ['0000', '0001']
    assert [os.path.basename(s) for s in held] == ['0002']
    train, held = data.split_real_scenes(root, ['0002'], train=['0001'])
    assert [os.path.basename(s) for s in train] == ['0001']
    with pytest.raises(ValueError):
        data.split_real_scenes(root, ['0002'], train=['0001', '0002'])
    with pytest.raises(FileNotFoundError):
        data.split_real_scenes(root, ['0009'])


def test_heldout_refused_as_source(root):
    _, held = data.split_real_scenes(root, ['0002'])
    with pytest.raises(ValueError):
        data.assert_not_heldout([os.path.join(root, '0002')], held)
    data.assert_not_heldout([os.path.join(root, '0000')], held)


def test_find_scenes_and_class_names(root):
    assert [os.path.basename(s) for s in data.find_scenes(root)] == ['0000', '0001', '0002']
    assert data.class_names(os.path.join(root, '0000')) == ['002_master_chef_can', '003_cracker_box']


@pytest.mark.skipif(not os.path.isdir(REAL), reason='../shared/data/ycbv not present')
def test_real_split_never_contains_0002():
    train, held = data.split_real_scenes(REAL, ['0002'])
    assert sorted(os.path.basename(s) for s in train) == ['0000', '0001']
    assert [os.path.basename(s) for s in held] == ['0002']


# ------------------------------------------------------------------------------- cache
def test_cache_roundtrip_and_tiny_instances(root, tmp_path):
    scene = os.path.join(root, '0000')
    logs = []
    c, spent = data.SceneCache.build_or_open(scene, str(tmp_path / 'cache'), size=(48, 64),
                                              log=logs.append)
    assert len(c) == 3 and spent > 0 and logs
    rgb, lab = data.read_frame(scene, '000002')
    assert c.images.shape == (3, 48, 64, 3) and c.labels.shape == (3, 48, 64)
    assert np.array_equal(c.labels[1], cv2.resize(data.clean_label(lab), (64, 48),
                                                   interpolation=cv2.INTER_NEAREST))
    assert 9 not in np.unique(c.labels)                 # the 20 px instance is ignored
    assert [i[0] for i in c.instances[1]] == data.label_instances(lab) == [3, 5, 7]
    # second open: no rebuild
    logs.clear()
    c2, spent2 = data.SceneCache.build_or_open(scene, str(tmp_path / 'cache'), size=(48, 64),
                                                log=logs.append)
    assert spent2 == 0 and not logs and np.array_equal(c2.images, c.images)


def test_targets_from_instances():
    inst = np.zeros((10, 20), np.uint8)
    inst[2:5, 4:10] = 1
    inst[6:10, 0:3] = 2
    t, m = data.targets_from_instances(inst, [4, 0])   # instance 2 dropped
    assert torch.allclose(t, torch.tensor([[4 / 20, 2 / 10, 10 / 20, 5 / 10, 3]]))
    assert m.shape == (1, 10, 20) and m.sum() == 18
    t, m = data.targets_from_instances(inst, [4, 6])
    assert t[:, 4].tolist() == [3, 5] and m.shape == (2, 10, 20)


def test_network_input_normalisation():
    rgb = np.zeros((2, 2, 3), np.uint8)
    rgb[..., 0] = 255                                   # red
    x = data.to_network_input(rgb)
    assert x.shape == (3, 2, 2)
    assert x[2, 0, 0].item() == pytest.approx((255 - 123.68) / 58.40, rel=1e-5)   # R last (BGR)
    assert x[0, 0, 0].item() == pytest.approx((0 - 103.94) / 57.38, rel=1e-5)


# ------------------------------------------------------------------------------- augment
def test_paste_occludes_and_drops_small():
    img = np.zeros((20, 20, 3), np.uint8)
    inst = np.zeros((20, 20), np.uint8)
    inst[0:10, 0:10] = 1                                 # 100 px, class 4
    inst[12:20, 12:20] = 2                               # 64 px, class 6
    classes = [4, 6]
    patch = np.full((8, 8, 3), 200, np.uint8)
    mask = np.ones((8, 8), np.float32)
    classes = augment.paste(img, inst, classes, patch, mask, 11, 12, 12)   # covers instance 2
    assert classes == [4, 6, 11]
    assert (inst == 2).sum() == 0 and (inst == 3).sum() == 64
    inst, classes = augment.drop_small(inst, classes, 30)
    assert classes == [4, 0, 11]
    # partial occlusion of instance 1: 100 - 36 = 64 px left
    classes = augment.paste(img, inst, classes, patch[:6, :6], mask[:6, :6], 2, 4, 4)
    assert (inst == 1).sum() == 64 and classes[-1] == 2
    assert img[5, 5].tolist() == [200, 200, 200]


def _trainset(root, tmp_path, size=(64, 64)):
    train, held = data.split_real_scenes(root, ['0002'])
    caches, _ = data.build_caches(train, str(tmp_path / 'cache'), size=(48, 64), log=lambda m: None)
    cfg = augment.AugmentConfig(paste_min_area=50, min_area_cache=10)
    return data.TrainSet(caches, [], size, cfg, min_area_out=10), held


def test_copy_paste_sources_exclude_heldout(root, tmp_path):
    ts, held = _trainset(root, tmp_path)
    scenes = {os.path.basename(c.scene) for c, _, _ in ts.bank.frames}
    assert scenes == {'0000', '0001'}
    assert len(ts.bank) > 0


def test_copy_paste_updates_masks(root, tmp_path):
    ts, _ = _trainset(root, tmp_path)
    rng = np.random.default_rng(3)
    img, lab = ts.frame(0)
    inst, classes = augment.label_to_instances(lab)
    cfg = augment.AugmentConfig(min_area_cache=10, paste_scale=(1.0, 1.0), paste_rot=0)
    img2, inst2, cls2 = augment.copy_paste(img, inst, classes, ts.bank, rng, 3, cfg)
    assert len(cls2) >= len(classes)
    # every kept instance is non-empty and at least min_area; dropped ones have no pixels
    counts = np.bincount(inst2.ravel(), minlength=len(cls2) + 1)
    for k, c in enumerate(cls2, start=1):
        assert (counts[k] >= 10) if c > 0 else (counts[k] == 0)
    # pasted pixels changed the image where new instances lie
    new = inst2 > len(classes)
    if new.any():
        assert (img2[new] != img[new]).any()


def test_sample_shapes_and_determinism(root, tmp_path):
    ts, _ = _trainset(root, tmp_path)
    a = ts.batch(np.random.default_rng([1, 5]), 3)
    b = ts.batch(np.random.default_rng([1, 5]), 3)
    assert a[0].shape == (3, 3, 64, 64)
    assert torch.equal(a[0], b[0])
    for t1, t2, m1 in zip(a[1], b[1], a[2]):
        assert torch.equal(t1, t2)
        assert m1.shape[0] == t1.shape[0] and m1.shape[1:] == (64, 64)
        if len(t1):
            assert (t1[:, 2] > t1[:, 0]).all() and (t1[:, 3] > t1[:, 1]).all()
            assert ((t1[:, :4] >= 0) & (t1[:, :4] <= 1)).all()
            assert set(t1[:, 4].long().tolist()) <= {2, 4, 6, 10, 8}   # class ids 3,5,7 (+pasted)


def test_photometric_changes_colour_not_geometry():
    rng = np.random.default_rng(0)
    img = np.full((8, 8, 3), 120, np.uint8)
    img[:4] = (200, 40, 40)
    cfg = augment.AugmentConfig(p_photometric=1.0, noise_std=0, p_blur=0)
    out = augment.photometric(img, rng, cfg)
    assert out.shape == img.shape and out.dtype == np.uint8
    assert not np.array_equal(out, img)
    assert (out[:4] == out[0, 0]).all() and (out[4:] == out[4, 0]).all()


def test_valset_full_resolution_gt(root):
    _, held = data.split_real_scenes(root, ['0002'])
    vs = data.ValSet(held, num_frames=2)
    assert len(vs) == 2
    it = vs.items[0]
    assert it['rgb'].shape == (96, 128, 3)
    _, lab = data.read_frame(held[0], it['fid'])
    assert it['gt_classes'] == data.label_instances(lab) and 9 not in it['gt_classes']
    assert it['gt_masks'].shape == (len(it['gt_classes']), 96, 128)
    for c, m in zip(it['gt_classes'], it['gt_masks']):
        assert np.array_equal(m, lab == c)


def test_rendered_and_real_sources_mix(root, tmp_path):
    """With rendered scenes, backgrounds and cut-outs come from both sources."""
    make_scene(str(tmp_path / "render" / "seed-1"), frames=4, seed=7, tiny=False)
    train, _ = data.split_real_scenes(root, ['0002'])
    real_c, _ = data.build_caches(train, str(tmp_path / 'cache'), size=(48, 64), log=lambda m: None)
    rend_c, _ = data.build_caches(data.find_scenes(str(tmp_path / 'render')), str(tmp_path / 'cache'),
                                  size=(48, 64), log=lambda m: None)
    cfg = augment.AugmentConfig(paste_min_area=50, min_area_cache=10)
    ts = data.TrainSet(real_c, rend_c, (64, 64), cfg, min_area_out=10)
    assert len(ts.real_idx) == 6 and len(ts.rend_idx) == 4
    assert ts.bank.by_source[True] and ts.bank.by_source[False]
    rng = np.random.default_rng(0)
    srcs = [ts.bank.draw(rng, cfg.p_paste_source_real) for _ in range(200)]
    share_real = np.mean([ts.frames[k][2] for k, _, _ in srcs])
    assert 0.15 < share_real < 0.45                     # p_paste_source_real = 0.3
    imgs, tg, ms, _ = ts.batch(rng, 4)
    assert imgs.shape == (4, 3, 64, 64)
