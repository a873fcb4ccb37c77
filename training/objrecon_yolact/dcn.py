"""Modulated deformable convolution (DCNv2) as in the official YOLACT++ (`DCN` of DCNv2).

State-dict layout (official): ``weight`` [Cout, Cin, k, k], ``bias`` [Cout] and
``conv_offset_mask`` (a k x k conv, same stride/padding, to 3*k*k channels, bias).

    om     = conv_offset_mask(x)
    offset = om[:, :2kk]            (torchvision layout: channel 2t = dy, 2t+1 = dx of tap t)
    mask   = sigmoid(om[:, 2kk:])
    y      = torchvision.ops.deform_conv2d(x, offset, weight, bias, stride, padding, dilation, mask)

For ONNX export the whole ``(x, om) -> y`` step is one custom node ``objrecon::DeformConv2d``
(inputs x, om (raw), weight, bias; int attributes stride, padding, dilation); see `export_mode`.
"""

from __future__ import annotations

import contextlib
import math

import numpy as np
import torch
import torch.nn as nn
import torchvision

_EXPORT = [False]


@contextlib.contextmanager
def export_mode(enabled: bool = True):
    """Within this context DCN modules (and the model's shape handling) trace for ONNX."""
    old = _EXPORT[0]
    _EXPORT[0] = enabled
    try:
        yield
    finally:
        _EXPORT[0] = old


def is_exporting() -> bool:
    return _EXPORT[0]


def deform_conv2d_om(x, om, weight, bias, stride: int = 1, padding: int = 1, dilation: int = 1):
    """DCNv2 from the raw 3*k*k-channel offset/mask tensor (the custom node's semantics)."""
    kk = weight.shape[2] * weight.shape[3]
    offset = om[:, : 2 * kk]
    mask = torch.sigmoid(om[:, 2 * kk: 3 * kk])
    return torchvision.ops.deform_conv2d(x, offset, weight, bias, stride=(stride, stride),
                                         padding=(padding, padding),
                                         dilation=(dilation, dilation), mask=mask)


class DeformConv2dFunction(torch.autograd.Function):
    """Forward-only wrapper whose `symbolic` emits the objrecon::DeformConv2d node."""

    @staticmethod
    def forward(ctx, x, om, weight, bias, stride: int, padding: int, dilation: int):
        return deform_conv2d_om(x, om, weight, bias, stride, padding, dilation)

    @staticmethod
    def symbolic(g, x, om, weight, bias, stride, padding, dilation):
        y = g.op("objrecon::DeformConv2d", x, om, weight, bias,
                 stride_i=int(stride), padding_i=int(padding), dilation_i=int(dilation))
        # shapes are unknown here in torch 1.13; export.py fills them in afterwards
        return y


class DCN(nn.Module):
    def __init__(self, in_channels: int, out_channels: int, kernel_size: int = 3,
                 stride: int = 1, padding: int = 1, dilation: int = 1):
        super().__init__()
        self.in_channels = in_channels
        self.out_channels = out_channels
        self.kernel_size = kernel_size
        self.stride = stride
        self.padding = padding
        self.dilation = dilation
        self.weight = nn.Parameter(torch.empty(out_channels, in_channels, kernel_size, kernel_size))
        self.bias = nn.Parameter(torch.zeros(out_channels))
        self.conv_offset_mask = nn.Conv2d(in_channels, 3 * kernel_size * kernel_size, kernel_size,
                                          stride=stride, padding=padding, dilation=dilation,
                                          bias=True)
        self.reset_parameters()

    def reset_parameters(self):
        # as the official DCNv2: uniform(+-1/sqrt(fan_in)), zero bias, zero offsets/masks
        stdv = 1.0 / math.sqrt(self.in_channels * self.kernel_size * self.kernel_size)
        with torch.no_grad():
            self.weight.uniform_(-stdv, stdv)
            self.bias.zero_()
            self.conv_offset_mask.weight.zero_()
            self.conv_offset_mask.bias.zero_()

    def forward(self, x):
        om = self.conv_offset_mask(x)
        if is_exporting():
            return DeformConv2dFunction.apply(x, om, self.weight, self.bias, self.stride,
                                              self.padding, self.dilation)
        # looked up at call time: train.py may swap in dcn_fast.deform_conv2d_grid
        return deform_conv2d_om(x, om, self.weight, self.bias, self.stride, self.padding,
                                self.dilation)

    def extra_repr(self):
        return (f"{self.in_channels}, {self.out_channels}, kernel_size={self.kernel_size}, "
                f"stride={self.stride}, padding={self.padding}, dilation={self.dilation}")


def deform_conv2d_naive(x, om, weight, bias, stride=1, padding=1, dilation=1):
    """Plain-loop numpy DCNv2 (the definition), for tests and the cv2 custom layer.

    x [N, C, H, W], om [N, 3kk, Ho, Wo], weight [Co, C, k, k], bias [Co] -> [N, Co, Ho, Wo].
    Bilinear sampling with zeros outside the image; a sample at (py, px) uses the four integer
    neighbours, each taken only if inside [0, H) x [0, W) (torchvision's rule: the sample
    contributes nothing when py <= -1, py >= H, px <= -1 or px >= W).
    """
    x = np.asarray(x, dtype=np.float64)
    om = np.asarray(om, dtype=np.float64)
    w = np.asarray(weight, dtype=np.float64)
    b = np.zeros(w.shape[0]) if bias is None else np.asarray(bias, dtype=np.float64)
    n, c, h, wd = x.shape
    co, _, kh, kw = w.shape
    kk = kh * kw
    ho = (h + 2 * padding - dilation * (kh - 1) - 1) // stride + 1
    wo = (wd + 2 * padding - dilation * (kw - 1) - 1) // stride + 1
    assert om.shape == (n, 3 * kk, ho, wo), (om.shape, (n, 3 * kk, ho, wo))
    mask = 1.0 / (1.0 + np.exp(-om[:, 2 * kk:]))
    cols = np.zeros((n, c, kk, ho, wo))
    for bi in range(n):
        for t in range(kk):
            ki, kj = divmod(t, kw)
            for oy in range(ho):
                for ox in range(wo):
                    py = oy * stride - padding + ki * dilation + om[bi, 2 * t, oy, ox]
                    px = ox * stride - padding + kj * dilation + om[bi, 2 * t + 1, oy, ox]
                    val = np.zeros(c)
                    if -1 < py < h and -1 < px < wd:
                        y0 = int(math.floor(py))
                        x0 = int(math.floor(px))
                        ly, lx = py - y0, px - x0
                        for yy, wy in ((y0, 1 - ly), (y0 + 1, ly)):
                            for xx, wx in ((x0, 1 - lx), (x0 + 1, lx)):
                                if 0 <= yy < h and 0 <= xx < wd:
                                    val += wy * wx * x[bi, :, yy, xx]
                    cols[bi, :, t, oy, ox] = val * mask[bi, t, oy, ox]
    y = np.einsum("ock,nckyx->noyx", w.reshape(co, c, kk), cols, optimize=True)
    return y + b[None, :, None, None]


def deform_conv2d_np(x, om, weight, bias, stride=1, padding=1, dilation=1):
    """Vectorised numpy DCNv2 (float32), same semantics as `deform_conv2d_naive`; used as
    OpenCV custom layer in the export checks."""
    x = np.asarray(x, dtype=np.float32)
    om = np.asarray(om, dtype=np.float32)
    w = np.asarray(weight, dtype=np.float32)
    n, c, h, wd = x.shape
    co, _, kh, kw = w.shape
    kk = kh * kw
    ho, wo = om.shape[2], om.shape[3]
    off = om[:, : 2 * kk].reshape(n, kk, 2, ho, wo)
    mask = 1.0 / (1.0 + np.exp(-om[:, 2 * kk: 3 * kk]))
    t = np.arange(kk)
    ky = (t // kw * dilation).reshape(1, kk, 1, 1)
    kx = (t % kw * dilation).reshape(1, kk, 1, 1)
    oy = (np.arange(ho) * stride - padding).reshape(1, 1, ho, 1)
    ox = (np.arange(wo) * stride - padding).reshape(1, 1, 1, wo)
    py = (oy + ky + off[:, :, 0]).astype(np.float32)
    px = (ox + kx + off[:, :, 1]).astype(np.float32)
    inside = (py > -1) & (py < h) & (px > -1) & (px < wd)
    y0 = np.floor(py).astype(np.int64)
    x0 = np.floor(px).astype(np.int64)
    ly = py - y0
    lx = px - x0
    out = np.empty((n, co, ho, wo), np.float32)
    xf = x.reshape(n, c, h * wd)
    wm = w.reshape(co, c * kk)
    for b in range(n):
        cols = np.zeros((c, kk * ho * wo), np.float32)
        for dy, wy in ((0, 1 - ly[b]), (1, ly[b])):
            for dx, wx in ((0, 1 - lx[b]), (1, lx[b])):
                yy = y0[b] + dy
                xx = x0[b] + dx
                ok = inside[b] & (yy >= 0) & (yy < h) & (xx >= 0) & (xx < wd)
                idx = np.where(ok, yy * wd + xx, 0).reshape(-1)
                wgt = (np.where(ok, wy * wx, 0.0) * mask[b]).reshape(-1).astype(np.float32)
                cols += xf[b][:, idx] * wgt[None]
        out[b] = (wm @ cols.reshape(c * kk, ho * wo)).reshape(co, ho, wo)
    if bias is not None:
        out += np.asarray(bias, dtype=np.float32).reshape(1, -1, 1, 1)
    return out
