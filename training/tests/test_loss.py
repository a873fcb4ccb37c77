"""Prior matching, box encoding / decoding, the YOLACT++ losses (hand-computed cases) and the
overfit test (the total loss falls on a fixed tiny batch)."""
import os
os.environ.setdefault('OMP_WAIT_POLICY', 'PASSIVE')  # idle OpenMP threads sleep (shared cores)
import math
import sys

import numpy as np
import pytest
import torch
import torch.nn as nn
import torch.nn.functional as F

sys.path.insert(0, os.path.join(os.path.dirname(__file__), '..'))
from objrecon_yolact import box_utils as bu  # noqa: E402
from objrecon_yolact.loss import LossConfig, YolactLoss  # noqa: E402

torch.set_num_threads(2)


def cs(x1, y1, x2, y2):
    """corner -> centre-size row."""
    return [(x1 + x2) / 2, (y1 + y2) / 2, x2 - x1, y2 - y1]


# ------------------------------------------------------------------------------- boxes
def test_encode_hand_case():
    prior = torch.tensor([[0.5, 0.5, 0.2, 0.2]])
    gt = torch.tensor([[0.40, 0.45, 0.64, 0.65]])      # centre (0.52, 0.55), size (0.24, 0.20)
    loc = bu.encode(gt, prior)
    want = torch.tensor([[0.02 / (0.1 * 0.2), 0.05 / (0.1 * 0.2), math.log(1.2) / 0.2, 0.0]])
    assert torch.allclose(loc, want, atol=1e-5)
    assert torch.allclose(bu.decode(loc, prior), gt, atol=1e-6)


def test_decode_hand_case():
    prior = torch.tensor([[0.3, 0.4, 0.2, 0.1]])
    loc = torch.tensor([[1.0, -2.0, 0.0, 5.0 * math.log(2.0)]])   # w stays, h doubles
    # centre (0.3 + 0.1*0.2, 0.4 - 2*0.1*0.1) = (0.32, 0.38); size (0.2, 0.2)
    assert torch.allclose(bu.decode(loc, prior), torch.tensor([[0.22, 0.28, 0.42, 0.48]]), atol=1e-6)


def test_encode_decode_roundtrip():
    g = torch.Generator().manual_seed(0)
    pri = torch.rand(50, 4, generator=g) * 0.5 + 0.1
    loc = torch.randn(50, 4, generator=g)
    assert torch.allclose(bu.encode(bu.decode(loc, pri), pri), loc, atol=1e-4)


def test_jaccard_hand_case():
    a = torch.tensor([[0.0, 0.0, 2.0, 2.0]])
    b = torch.tensor([[1.0, 1.0, 3.0, 3.0], [0.0, 0.0, 2.0, 2.0], [5.0, 5.0, 6.0, 6.0]])
    assert torch.allclose(bu.jaccard(a, b), torch.tensor([[1 / 7, 1.0, 0.0]]))
    # crowd: intersection over the area of a
    assert torch.allclose(bu.jaccard(a, b, iscrowd=True), torch.tensor([[0.25, 1.0, 0.0]]))


def test_match_thresholds_hand_case():
    priors = torch.tensor([cs(0, 0, .5, .5),      # IoU 1 with A           -> positive A
                           cs(.5, .5, 1, 1),      # IoU 0.81 with B        -> positive B
                           cs(.25, .25, .75, .75),  # IoU 1/7 with A        -> background
                           cs(.1, .1, .5, .5),    # IoU 0.64 with A        -> positive A
                           cs(0, 0, .5, .225)])   # IoU 0.45 with A        -> neutral
    truths = torch.tensor([[0, 0, .5, .5], [.55, .55, 1, 1]])
    labels = torch.tensor([3, 5])
    loc_t, conf_t, idx_t = bu.match(truths, labels, priors, 0.5, 0.4)
    assert conf_t.tolist() == [4, 6, 0, 4, -1]
    assert idx_t[[0, 1, 3]].tolist() == [0, 1, 0]
    assert torch.allclose(loc_t[0], torch.zeros(4), atol=1e-6)
    assert torch.allclose(loc_t[1], bu.encode(truths[1:2], priors[1:2])[0])


def test_match_forces_best_prior_for_every_gt():
    # the small box overlaps every prior below the negative threshold, yet gets its best prior
    priors = torch.tensor([cs(0, 0, .5, .5), cs(.5, .5, 1, 1), cs(0, .5, .5, 1)])
    truths = torch.tensor([[.05, .05, .15, .15],     # IoU 0.04 with prior 0
                           [.5, .5, 1, 1]])
    loc_t, conf_t, idx_t = bu.match(truths, torch.tensor([7, 2]), priors)
    assert conf_t.tolist() == [8, 3, 0]
    assert idx_t[:2].tolist() == [0, 1]


def test_match_greedy_one_prior_per_gt():
    # both boxes prefer prior 0; the better overlap (X, 0.9) takes it, Y is moved to prior 1
    priors = torch.tensor([cs(0, 0, 1, 1), cs(0, 0, .5, 1), cs(.9, .9, 1, 1)])
    truths = torch.tensor([[0, 0, .9, 1], [0, 0, .8, 1]])
    _, conf_t, idx_t = bu.match(truths, torch.tensor([0, 1]), priors)
    assert conf_t[:2].tolist() == [1, 2]
    assert idx_t[:2].tolist() == [0, 1]


def test_match_crowd_and_empty():
    priors = torch.tensor([cs(0, 0, .5, .5), cs(.5, .5, 1, 1), cs(.6, .6, .8, .8)])
    truths = torch.tensor([[0, 0, .5, .5]])
    crowd = torch.tensor([[.5, .5, 1, 1]])
    _, conf_t, _ = bu.match(truths, torch.tensor([0]), priors, crowd_boxes=crowd, crowd_thresh=0.7)
    assert conf_t.tolist() == [1, -1, -1]       # inside the crowd box: neutral, not background
    _, conf_t, _ = bu.match(torch.zeros(0, 4), torch.zeros(0, dtype=torch.long), priors)
    assert conf_t.tolist() == [0, 0, 0]


def test_crop_hand_case():
    m = torch.ones(4, 4, 1)
    box = torch.tensor([[0.25, 0.25, 0.75, 0.75]])        # pixels 1..2
    c0 = bu.crop(m, box, padding=0)[:, :, 0]
    want = torch.zeros(4, 4)
    want[1:3, 1:3] = 1
    assert torch.equal(c0, want)
    c1 = bu.crop(m, box, padding=1)[:, :, 0]             # 0..3
    assert torch.equal(c1, torch.ones(4, 4))


# ------------------------------------------------------------------------------- losses
def _fixed_case(num_classes=4):
    """One image, 16x16 input, 4x4 prototypes, two priors: prior 0 is exactly the gt box
    (top-left quarter), prior 1 far away."""
    priors = torch.tensor([cs(0, 0, .5, .5), cs(.75, .75, 1, 1)])
    target = torch.tensor([[0, 0, .5, .5, 2.0]])            # class index 2 -> conf 3
    mask = torch.zeros(1, 16, 16)
    mask[0, :8, :8] = 1
    pred = {
        'loc': torch.zeros(1, 2, 4),
        'conf': torch.zeros(1, 2, num_classes),
        'mask': torch.zeros(1, 2, 1),
        'priors': priors,
        'proto': torch.zeros(1, 4, 4, 1),
        'segm': torch.zeros(1, num_classes - 1, 2, 2),
    }
    return pred, [target], [mask]


def test_losses_hand_case():
    pred, tg, ms = _fixed_case()
    losses = YolactLoss(LossConfig(num_classes=4))(pred, tg, ms, [0])
    # boxes: the prior is the gt box and loc = 0 -> no box loss
    assert losses['B'].item() == pytest.approx(0.0, abs=1e-6)
    # conf: 1 positive + (3:1 -> all) 1 negative, uniform logits -> 2 log 4
    assert losses['C'].item() == pytest.approx(2 * math.log(4), rel=1e-5)
    # mask: sigmoid(0) = 0.5 on the 3x3 crop (2x2 box + 1 px padding), 0 outside: 9 log 2,
    # / (box 2 px * 2 px) * 16 px, * 6.125 / 16
    assert losses['M'].item() == pytest.approx(9 * math.log(2) * 4 * 6.125 / 16, rel=1e-5)
    # semantic segmentation: logits 0 -> log 2 per element, 3 classes x 4 px / 4 px
    assert losses['S'].item() == pytest.approx(3 * math.log(2), rel=1e-5)
    # the gt mask is 4 px at prototype size (<= 25): no mask-IoU loss
    assert 'I' not in losses


def test_ohem_picks_hardest_negatives():
    cfg = LossConfig(num_classes=3)
    crit = YolactLoss(cfg)
    conf = torch.zeros(1, 8, 3)
    # background margin of negatives: higher class-1 logit = harder
    hard = torch.tensor([0., 5., 1., 4., 0.5, 3., 2., 0.])
    conf[0, :, 1] = hard
    conf_t = torch.zeros(1, 8, dtype=torch.long)
    conf_t[0, 0] = 2
    conf_t[0, 7] = -1                                  # neutral, never mined
    pos = conf_t > 0
    got = crit.ohem_conf_loss(conf, conf_t, pos)
    sel = [0, 1, 3, 5]                                 # the positive + the 3 hardest negatives
    want = F.cross_entropy(conf[0, sel], conf_t[0, sel], reduction='sum')
    assert got.item() == pytest.approx(want.item(), rel=1e-6)


def test_mask_iou_loss_targets():
    """A 12x12 gt mask (> 25 px) gives an I loss with target IoU of the binarised prediction."""
    num_classes = 3
    priors = torch.tensor([cs(0, 0, .5, .5)])
    target = torch.tensor([[0, 0, .5, .5, 1.0]])
    mask = torch.zeros(1, 24, 24)
    mask[0, :12, :12] = 1
    proto = torch.zeros(1, 24, 24, 1)
    proto[0, :6, :12, 0] = 10.0                        # predicted mask = top half of the box
    pred = {'loc': torch.zeros(1, 1, 4), 'conf': torch.zeros(1, 1, num_classes),
            'mask': torch.ones(1, 1, 1), 'priors': priors, 'proto': proto}
    seen = {}

    class IoUNet(nn.Module):
        def forward(self, x):
            seen['x'] = x
            return torch.zeros(x.shape[0], num_classes - 1)

    losses = YolactLoss(LossConfig(num_classes=num_classes))(pred, [target], [mask], [0], IoUNet())
    # IoU = 72 / 144 = 0.5, predicted 0 -> smooth-L1 0.5 * 0.5^2 = 0.125, x 25, / 1 positive
    assert losses['I'].item() == pytest.approx(0.125 * 25, rel=1e-5)
    assert seen['x'].shape == (1, 1, 24, 24)


# ------------------------------------------------------------------------------- overfit
class TinyYolact(nn.Module):
    """A small stand-in with the official training outputs (for fast loss / train tests):
    stride-4 prototypes, two prediction levels (stride 8 and 16, 3 anchors each)."""

    def __init__(self, num_classes=4, size=128, k=8, cfg=None):
        super().__init__()
        self.cfg = cfg
        self.num_classes, self.k = num_classes, k
        self.stem = nn.Sequential(nn.Conv2d(3, 16, 3, 2, 1), nn.BatchNorm2d(16), nn.ReLU(),
                                  nn.Conv2d(16, 32, 3, 2, 1), nn.BatchNorm2d(32), nn.ReLU())
        self.c8 = nn.Sequential(nn.Conv2d(32, 32, 3, 2, 1), nn.ReLU())
        self.c16 = nn.Sequential(nn.Conv2d(32, 32, 3, 2, 1), nn.ReLU())
        self.proto = nn.Conv2d(32, k, 3, 1, 1)
        self.na = 3
        self.head = nn.Conv2d(32, self.na * (4 + num_classes + k), 3, 1, 1)
        self.segm = nn.Conv2d(32, num_classes - 1, 1)
        self.maskiou_net = nn.Sequential(nn.Conv2d(1, 8, 3, 2, 1), nn.ReLU(),
                                         nn.Conv2d(8, num_classes - 1, 3, 2, 1), nn.ReLU(),
                                         nn.AdaptiveMaxPool2d(1), nn.Flatten())
        pri = []
        for n, s in ((size // 8, 0.2), (size // 16, 0.45)):
            for j in range(n):
                for i in range(n):
                    for ar in (1.0, 0.5, 2.0):
                        pri.append([(i + .5) / n, (j + .5) / n, s * math.sqrt(ar), s / math.sqrt(ar)])
        self.register_buffer('priors', torch.tensor(pri))

    def forward(self, x):
        f4 = self.stem(x)
        f8 = self.c8(f4)
        f16 = self.c16(f8)
        outs = []
        for f in (f8, f16):
            h = self.head(f).permute(0, 2, 3, 1).reshape(x.shape[0], -1, 4 + self.num_classes + self.k)
            outs.append(h)
        h = torch.cat(outs, 1)
        conf = h[..., 4:4 + self.num_classes]
        if not self.training:
            conf = F.softmax(conf, -1)
        return {'loc': h[..., :4], 'conf': conf,
                'mask': torch.tanh(h[..., 4 + self.num_classes:]), 'priors': self.priors,
                'proto': F.relu(self.proto(f4)).permute(0, 2, 3, 1).contiguous(),
                'segm': self.segm(f8)}


def tiny_batch(size=128, n=2, seed=0):
    """Two images with coloured rectangles (one per class) and their targets."""
    rng = np.random.default_rng(seed)
    imgs, tg, ms = [], [], []
    for b in range(n):
        img = torch.zeros(3, size, size)
        boxes, masks = [], []
        for c in range(3):
            x0, y0 = rng.integers(0, size // 2, 2)
            w, h = rng.integers(size // 5, size // 2, 2)
            x1, y1 = min(size, x0 + w), min(size, y0 + h)
            m = torch.zeros(size, size)
            m[y0:y1, x0:x1] = 1
            for prev in masks:
                prev[m > 0] = 0
            img[:, m > 0] = 0
            img[c, m > 0] = 1.5
            masks.append(m)
            boxes.append([x0, y0, x1, y1, c])
        keep = [i for i, m in enumerate(masks) if m.sum() > 0]
        bx = []
        for i in keep:
            ys, xs = torch.nonzero(masks[i], as_tuple=True)
            bx.append([xs.min() / size, ys.min() / size, (xs.max() + 1) / size, (ys.max() + 1) / size,
                       boxes[i][4]])
        imgs.append(img)
        tg.append(torch.tensor(bx, dtype=torch.float32))
        ms.append(torch.stack([masks[i] for i in keep]))
    return torch.stack(imgs), tg, ms


def test_loss_decreases_overfit_tiny_batch():
    torch.manual_seed(0)
    net = TinyYolact(num_classes=4)
    crit = YolactLoss(LossConfig(num_classes=4))
    x, tg, ms = tiny_batch()
    opt = torch.optim.Adam(net.parameters(), lr=3e-3)
    hist = []
    for step in range(20):
        torch.manual_seed(step)
        losses = crit(net(x), tg, ms, [0, 0], net.maskiou_net)
        assert set(losses) >= {'B', 'C', 'M', 'S'}
        loss = sum(losses.values())
        hist.append({k: v.item() for k, v in losses.items()})
        opt.zero_grad()
        loss.backward()
        opt.step()
    tot = [sum(h.values()) for h in hist]
    assert np.mean(tot[-3:]) < 0.6 * np.mean(tot[:3]), tot
    for k in ('B', 'C', 'M'):
        assert hist[-1][k] < hist[0][k], (k, hist[0][k], hist[-1][k])


def test_real_light_model_losses_and_gradients():
    """The shipped light model at a small input: every loss is finite and positive, and the
    gradients reach the backbone, the prototypes, the head and the semantic-seg layer."""
    model = pytest.importorskip('objrecon_yolact.model')
    torch.manual_seed(0)
    net = model.build_model('yolact_plus_resnet18_light', input_size=96)
    net.train()
    crit = YolactLoss(LossConfig(num_classes=net.cfg.num_classes))
    x, tg, ms = tiny_batch(96, 1)
    losses = crit(net(x), tg, ms, [0], None)            # 24x24 prototypes: too small for maskiou_net
    assert set(losses) == {'B', 'C', 'M', 'S'}
    assert all(torch.isfinite(v) and v.item() > 0 for v in losses.values()), losses
    sum(losses.values()).backward()
    for name in ('backbone.conv1.weight', 'proto_net.0.weight',
                 'prediction_layers.0.conf_layer.weight', 'semantic_seg_conv.weight'):
        g = dict(net.named_parameters())[name].grad
        assert g is not None and g.abs().sum() > 0, name
