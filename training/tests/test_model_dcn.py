"""DCN: the module against a plain-loop definition on tiny inputs; placement rules."""
import numpy as np
import pytest
import torch
import torch.nn.functional as F

from objrecon_yolact.config import get_config
from objrecon_yolact.dcn import DCN, deform_conv2d_naive, deform_conv2d_np, deform_conv2d_om
from objrecon_yolact.model import Yolact, dcn_placement

torch.set_num_threads(2)


@pytest.mark.parametrize("stride", [1, 2])
def test_dcn_module_vs_naive_loop(stride):
    g = torch.Generator().manual_seed(stride)
    m = DCN(3, 4, 3, stride=stride, padding=1)
    with torch.no_grad():
        m.weight.copy_(torch.randn(m.weight.shape, generator=g))
        m.bias.copy_(torch.randn(4, generator=g))
        m.conv_offset_mask.weight.copy_(torch.randn(m.conv_offset_mask.weight.shape, generator=g))
        m.conv_offset_mask.bias.copy_(torch.randn(27, generator=g) * 2)
    x = torch.randn(2, 3, 6, 7, generator=g)
    with torch.no_grad():
        om = m.conv_offset_mask(x)
        y = m(x)
    # offsets of several pixels, some samples outside the image
    assert float(om[:, :18].abs().max()) > 3
    ref = deform_conv2d_naive(x.numpy(), om.numpy(), m.weight.detach().numpy(),
                              m.bias.detach().numpy(), stride, 1, 1)
    assert y.shape == ref.shape == ((2, 4, 6, 7) if stride == 1 else (2, 4, 3, 4))
    np.testing.assert_allclose(y.numpy(), ref, atol=2e-5, rtol=1e-5)
    np.testing.assert_allclose(deform_conv2d_np(x.numpy(), om.numpy(), m.weight.detach().numpy(),
                                                m.bias.detach().numpy(), stride, 1, 1),
                               ref, atol=2e-5, rtol=1e-5)


def test_offset_layout_dy_then_dx():
    # one input pixel at (2, 3); a 1-channel DCN whose only tap is the centre (t = 4) with an
    # offset (dy, dx) = (1, -2): output (1, 5) samples (2, 3)
    x = torch.zeros(1, 1, 5, 7)
    x[0, 0, 2, 3] = 1.0
    w = torch.zeros(1, 1, 3, 3)
    w[0, 0, 1, 1] = 1.0
    om = torch.zeros(1, 27, 5, 7)
    om[:, 18:] = 40.0                          # mask = sigmoid(40) = 1
    om[0, 8, 1, 5] = 1.0                       # channel 2t = dy
    om[0, 9, 1, 5] = -2.0                      # channel 2t+1 = dx
    y = deform_conv2d_om(x, om, w, torch.zeros(1))
    assert float(y[0, 0, 1, 5]) == pytest.approx(1.0, abs=1e-6)
    assert float(y[0, 0, 2, 3]) == pytest.approx(1.0, abs=1e-6)     # zero offset: itself
    assert float(y.sum()) == pytest.approx(2.0, abs=1e-5)


def test_half_pixel_and_outside_samples():
    x = torch.arange(12, dtype=torch.float32).view(1, 1, 3, 4)
    w = torch.zeros(1, 1, 3, 3)
    w[0, 0, 1, 1] = 1.0
    om = torch.zeros(1, 27, 3, 4)
    om[:, 18:] = 40.0
    om[0, 9, 0, 0] = 0.5                        # (0, 0.5): mean of 0 and 1
    om[0, 8, 0, 1] = -0.5                       # (-0.5, 1): half of x[0, 1] (zeros outside)
    om[0, 8, 0, 2] = -1.0                       # (-1, 2): exactly outside -> 0
    om[0, 9, 2, 3] = 0.25                       # (2, 3.25): 0.75 * x[2, 3]
    y = deform_conv2d_om(x, om, w, torch.zeros(1))[0, 0]
    assert float(y[0, 0]) == pytest.approx(0.5, abs=1e-6)
    assert float(y[0, 1]) == pytest.approx(0.5, abs=1e-6)
    assert float(y[0, 2]) == pytest.approx(0.0, abs=1e-6)
    assert float(y[2, 3]) == pytest.approx(0.75 * 11, abs=1e-5)
    ref = deform_conv2d_naive(x.numpy(), om.numpy(), w.numpy(), np.zeros(1))
    np.testing.assert_allclose(y.numpy(), ref[0, 0], atol=1e-5)


def test_zero_offsets_is_half_a_conv():
    # official init: conv_offset_mask zero -> offsets 0, mask sigmoid(0) = 0.5
    g = torch.Generator().manual_seed(0)
    m = DCN(4, 5, 3, stride=2, padding=1)
    with torch.no_grad():
        m.bias.copy_(torch.randn(5, generator=g))
    x = torch.randn(1, 4, 9, 8, generator=g)
    with torch.no_grad():
        y = m(x)
        ref = 0.5 * F.conv2d(x, m.weight, None, stride=2, padding=1) + m.bias.view(1, -1, 1, 1)
    np.testing.assert_allclose(y.numpy(), ref.numpy(), atol=1e-5)


def test_dcn_backward_runs():
    m = DCN(2, 3, 3, stride=1, padding=1)
    x = torch.randn(1, 2, 5, 5, requires_grad=True)
    m(x).sum().backward()
    assert x.grad is not None and m.conv_offset_mask.weight.grad is not None


def test_placement_rules():
    r101 = dcn_placement(get_config("yolact_plus_resnet101"))
    assert r101 == {"1.0.conv2", "1.3.conv2", "3.0.conv2"} | {f"2.{b}.conv2" for b in range(0, 23, 3)}
    r50 = dcn_placement(get_config("yolact_plus_resnet50"))
    assert r50 == ({f"1.{b}.conv2" for b in range(4)} | {f"2.{b}.conv2" for b in range(6)}
                   | {f"3.{b}.conv2" for b in range(3)})
    light = dcn_placement(get_config("yolact_plus_resnet18_light"))
    # 3x3 convs of each stage in order: b0.conv1 (0), b0.conv2 (1), b1.conv1 (2), b1.conv2 (3)
    assert light == {f"{s}.0.conv1" for s in (1, 2, 3)} | {f"{s}.1.conv2" for s in (1, 2, 3)}
    net = Yolact(get_config("yolact_plus_resnet18_light"))
    names = {n for n, m in net.named_modules() if isinstance(m, DCN)}
    assert names == {f"backbone.layers.{p.split('.')[0]}.{p.split('.')[1]}.{p.split('.')[2]}"
                     for p in light}

