"""The grid_sample DCNv2 (training path) against torchvision's deform_conv2d (the oracle)."""

import torch

from objrecon_yolact.dcn import deform_conv2d_om
from objrecon_yolact.dcn_fast import deform_conv2d_grid


def _case(seed, c, h, w, stride, dilation, scale):
    g = torch.Generator().manual_seed(seed)
    x = torch.randn(2, c, h, w, generator=g, dtype=torch.float64, requires_grad=True)
    ho = (h + 2 * dilation - 2 * dilation - 1) // stride + 1
    wo = (w + 2 * dilation - 2 * dilation - 1) // stride + 1
    om = (torch.randn(2, 27, ho, wo, generator=g, dtype=torch.float64) * scale).requires_grad_()
    wt = torch.randn(5, c, 3, 3, generator=g, dtype=torch.float64, requires_grad=True)
    b = torch.randn(5, generator=g, dtype=torch.float64, requires_grad=True)
    return x, om, wt, b, stride, dilation, dilation


def test_forward_and_gradients_match_torchvision():
    # offsets of several pixels push samples outside the image, where both read zeros
    for seed, (c, h, w, s, d, scale) in enumerate([(3, 9, 11, 1, 1, 2.5), (4, 10, 7, 2, 1, 4.0),
                                                    (2, 12, 12, 1, 2, 1.0)]):
        x, om, wt, b, stride, pad, dil = _case(seed, c, h, w, s, d, scale)
        y_ref = deform_conv2d_om(x, om, wt, b, stride, pad, dil)
        y = deform_conv2d_grid(x, om, wt, b, stride, pad, dil)
        assert y.shape == y_ref.shape
        assert torch.allclose(y, y_ref, atol=1e-9, rtol=0)
        gy = torch.randn_like(y)
        g_ref = torch.autograd.grad((y_ref * gy).sum(), (x, om, wt, b))
        g = torch.autograd.grad((y * gy).sum(), (x, om, wt, b))
        for a, r in zip(g, g_ref):
            # the offset gradient is discontinuous at integer sample positions; none lie there
            assert torch.allclose(a, r, atol=1e-7, rtol=1e-6)
