"""DCNv2 forward through `grid_sample`: the training path.

torchvision's CPU `deform_conv2d` backward dominates a training step on a CPU. The same operator
can be written as one bilinear `grid_sample` over all k*k taps (zeros outside the image, pixel
centres at integer coordinates: `align_corners=True`), a modulation by the mask, and a 1x1
convolution with the reshaped weight. Both use the four integer neighbours of each sample and
take a neighbour only when it lies inside the image, so the results agree to float rounding
(tested against torchvision in tests/test_dcn_fast.py). Its backward is PyTorch's vectorised
grid_sample backward.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F


def deform_conv2d_grid(x: torch.Tensor, om: torch.Tensor, weight: torch.Tensor,
                       bias: torch.Tensor | None, stride: int = 1, padding: int = 1,
                       dilation: int = 1) -> torch.Tensor:
    """DCNv2 from the raw 3*k*k-channel offset/mask tensor (same semantics as
    `dcn.deform_conv2d_om`). x [N, C, H, W], om [N, 3kk, Ho, Wo] -> [N, Co, Ho, Wo]."""
    n, c, h, w = x.shape
    co, _, kh, kw = weight.shape
    kk = kh * kw
    ho, wo = om.shape[2], om.shape[3]
    off = om[:, : 2 * kk].reshape(n, kk, 2, ho, wo)
    mask = torch.sigmoid(om[:, 2 * kk: 3 * kk])  # [N, kk, Ho, Wo]
    t = torch.arange(kk, device=x.device)
    ky = (t // kw * dilation).to(x.dtype).view(1, kk, 1, 1)
    kx = (t % kw * dilation).to(x.dtype).view(1, kk, 1, 1)
    oy = (torch.arange(ho, device=x.device, dtype=x.dtype) * stride - padding).view(1, 1, ho, 1)
    ox = (torch.arange(wo, device=x.device, dtype=x.dtype) * stride - padding).view(1, 1, 1, wo)
    py = oy + ky + off[:, :, 0]  # [N, kk, Ho, Wo], pixel units
    px = ox + kx + off[:, :, 1]
    gy = py * (2.0 / max(h - 1, 1)) - 1.0
    gx = px * (2.0 / max(w - 1, 1)) - 1.0
    grid = torch.stack((gx, gy), dim=-1).reshape(n, kk * ho, wo, 2)
    cols = F.grid_sample(x, grid, mode="bilinear", padding_mode="zeros", align_corners=True)
    cols = cols.view(n, c, kk, ho, wo) * mask.unsqueeze(1)
    y = F.conv2d(cols.reshape(n, c * kk, ho, wo), weight.reshape(co, c * kk, 1, 1), bias)
    return y
