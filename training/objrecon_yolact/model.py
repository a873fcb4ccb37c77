"""YOLACT++ (docs/yolact.md), module and parameter names as in the official state dict.

    from objrecon_yolact.config import get_config
    from objrecon_yolact.model import Yolact
    net = Yolact(get_config("yolact_plus_resnet18_light"))
    out = net(x)          # x [B, 3, H, W]: BGR, (x - mean) / std

``forward`` returns a dict:
    loc    [B, N, 4]   box regressions (decode with variances 0.1 / 0.2 against ``priors``)
    conf   [B, N, C]   class logits in train mode, softmax in eval mode (C = num_classes, 0 = bg)
    mask   [B, N, 32]  mask coefficients (tanh)
    priors [N, 4]      (cx, cy, w, h), normalised
    proto  [B, Hp, Wp, 32]  prototypes (ReLU), Hp = Wp = input/4 (138 at 550)
    segm   [B, C-1, H3, W3] semantic segmentation logits on P3 (train mode only)
``net.maskiou_net(masks [M, 1, Hp, Wp])`` -> [M, C-1] predicted mask IoU per class.
"""

from __future__ import annotations

import math
from typing import Dict, List, Optional, Sequence, Set

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

from .config import YolactConfig, get_config
from .dcn import DCN, is_exporting
from .priors import priors_for_config


# ----------------------------------------------------------------------------- backbone

class Bottleneck(nn.Module):
    expansion = 4

    def __init__(self, inplanes, planes, stride=1, downsample=None, use_dcn=False):
        super().__init__()
        self.conv1 = nn.Conv2d(inplanes, planes, 1, bias=False)
        self.bn1 = nn.BatchNorm2d(planes)
        if use_dcn:
            self.conv2 = DCN(planes, planes, 3, stride=stride, padding=1)
        else:
            self.conv2 = nn.Conv2d(planes, planes, 3, stride=stride, padding=1, bias=False)
        self.bn2 = nn.BatchNorm2d(planes)
        self.conv3 = nn.Conv2d(planes, planes * 4, 1, bias=False)
        self.bn3 = nn.BatchNorm2d(planes * 4)
        self.relu = nn.ReLU(inplace=True)
        self.downsample = downsample

    def forward(self, x):
        out = self.relu(self.bn1(self.conv1(x)))
        out = self.relu(self.bn2(self.conv2(out)))
        out = self.bn3(self.conv3(out))
        res = x if self.downsample is None else self.downsample(x)
        return self.relu(out + res)


class BasicBlock(nn.Module):
    expansion = 1

    def __init__(self, inplanes, planes, stride=1, downsample=None, dcn1=False, dcn2=False):
        super().__init__()
        self.conv1 = (DCN(inplanes, planes, 3, stride=stride, padding=1) if dcn1 else
                      nn.Conv2d(inplanes, planes, 3, stride=stride, padding=1, bias=False))
        self.bn1 = nn.BatchNorm2d(planes)
        self.conv2 = (DCN(planes, planes, 3, stride=1, padding=1) if dcn2 else
                      nn.Conv2d(planes, planes, 3, stride=1, padding=1, bias=False))
        self.bn2 = nn.BatchNorm2d(planes)
        self.relu = nn.ReLU(inplace=True)
        self.downsample = downsample

    def forward(self, x):
        out = self.relu(self.bn1(self.conv1(x)))
        out = self.bn2(self.conv2(out))
        res = x if self.downsample is None else self.downsample(x)
        return self.relu(out + res)


def dcn_placement(cfg: YolactConfig) -> Set[str]:
    """The set of "stage.block.conv" names that are deformable (docs/yolact.md rule)."""
    if cfg.dcn_explicit is not None:
        return set(cfg.dcn_explicit)
    out = set()
    if cfg.block == "bottleneck":
        # official ResNetBackbone._make_layer: block 0 iff dcn_layers >= blocks; block i >= 1
        # iff i + dcn_layers >= blocks and i % dcn_interval == 0
        for s, (nb, nd) in enumerate(zip(cfg.layers, cfg.dcn_layers)):
            if nd <= 0:
                continue
            for b in range(nb):
                use = (nd >= nb) if b == 0 else ((b + nd) >= nb and b % cfg.dcn_interval == 0)
                if use:
                    out.add(f"{s}.{b}.conv2")
    else:
        # BasicBlock: the 3x3 convs of each stage of dcn_stages in order, every third one
        for s in cfg.dcn_stages:
            for b in range(cfg.layers[s]):
                for c in range(2):
                    if (2 * b + c) % cfg.dcn_interval == 0:
                        out.add(f"{s}.{b}.conv{c + 1}")
    return out


class ResNetBackbone(nn.Module):
    def __init__(self, cfg: YolactConfig):
        super().__init__()
        block = Bottleneck if cfg.block == "bottleneck" else BasicBlock
        base = int(round(64 * cfg.width))
        self.dcn = dcn_placement(cfg)
        self.conv1 = nn.Conv2d(3, base, 7, stride=2, padding=3, bias=False)
        self.bn1 = nn.BatchNorm2d(base)
        self.relu = nn.ReLU(inplace=True)
        self.maxpool = nn.MaxPool2d(3, stride=2, padding=1)
        self.layers = nn.ModuleList()
        self.channels: List[int] = []
        inplanes = base
        for s, nb in enumerate(cfg.layers):
            planes = base * 2 ** s
            stride = 1 if s == 0 else 2
            blocks = []
            for b in range(nb):
                st = stride if b == 0 else 1
                down = None
                if b == 0 and (st != 1 or inplanes != planes * block.expansion):
                    down = nn.Sequential(
                        nn.Conv2d(inplanes, planes * block.expansion, 1, stride=st, bias=False),
                        nn.BatchNorm2d(planes * block.expansion))
                if block is Bottleneck:
                    blk = Bottleneck(inplanes, planes, st, down,
                                     use_dcn=f"{s}.{b}.conv2" in self.dcn)
                else:
                    blk = BasicBlock(inplanes, planes, st, down,
                                     dcn1=f"{s}.{b}.conv1" in self.dcn,
                                     dcn2=f"{s}.{b}.conv2" in self.dcn)
                blocks.append(blk)
                inplanes = planes * block.expansion
            self.layers.append(nn.Sequential(*blocks))
            self.channels.append(inplanes)

    def forward(self, x):
        x = self.maxpool(self.relu(self.bn1(self.conv1(x))))
        outs = []
        for layer in self.layers:
            x = layer(x)
            outs.append(x)
        return outs


# ----------------------------------------------------------------------------- neck / heads

def _size(t: torch.Tensor):
    # Python ints: the traced graph gets constant sizes (static shapes for OpenCV DNN)
    return int(t.shape[2]), int(t.shape[3])


class FPN(nn.Module):
    def __init__(self, in_channels: Sequence[int], num_features: int, num_downsample: int):
        super().__init__()
        self.lat_layers = nn.ModuleList(
            [nn.Conv2d(c, num_features, 1) for c in reversed(in_channels)])
        self.pred_layers = nn.ModuleList(
            [nn.Conv2d(num_features, num_features, 3, padding=1) for _ in in_channels])
        self.downsample_layers = nn.ModuleList(
            [nn.Conv2d(num_features, num_features, 3, padding=1, stride=2)
             for _ in range(num_downsample)])

    def forward(self, convouts: List[torch.Tensor]) -> List[torch.Tensor]:
        n = len(convouts)
        out: List[Optional[torch.Tensor]] = [None] * n
        x = None
        for i, lat in enumerate(self.lat_layers):
            j = n - 1 - i
            y = lat(convouts[j])
            if x is not None:
                x = F.interpolate(x, size=_size(convouts[j]), mode="bilinear",
                                  align_corners=False)
                x = x + y
            else:
                x = y
            out[j] = x
        for i, pred in enumerate(self.pred_layers):
            j = n - 1 - i
            out[j] = F.relu(pred(out[j]))
        for down in self.downsample_layers:
            out.append(down(out[-1]))
        return out


class Interpolate(nn.Module):
    def __init__(self, scale_factor: float):
        super().__init__()
        self.scale_factor = scale_factor

    def forward(self, x):
        return F.interpolate(x, scale_factor=self.scale_factor, mode="bilinear",
                             align_corners=False)


def make_proto_net(in_channels: int, ch: int, mask_dim: int) -> nn.Sequential:
    # official mask_proto_net: 3 x (conv3x3, ReLU), bilinear x2, ReLU, conv3x3, ReLU, conv1x1
    # -> indices 0, 2, 4, 8, 10 hold parameters
    return nn.Sequential(
        nn.Conv2d(in_channels, ch, 3, padding=1), nn.ReLU(inplace=True),
        nn.Conv2d(ch, ch, 3, padding=1), nn.ReLU(inplace=True),
        nn.Conv2d(ch, ch, 3, padding=1), nn.ReLU(inplace=True),
        Interpolate(2), nn.ReLU(inplace=True),
        nn.Conv2d(ch, ch, 3, padding=1), nn.ReLU(inplace=True),
        nn.Conv2d(ch, mask_dim, 1))


class PredictionModule(nn.Module):
    def __init__(self, in_channels: int, head_channels: int, num_priors: int, num_classes: int,
                 mask_dim: int):
        super().__init__()
        self.num_priors = num_priors
        self.num_classes = num_classes
        self.mask_dim = mask_dim
        self.upfeature = nn.Sequential(nn.Conv2d(in_channels, head_channels, 3, padding=1),
                                       nn.ReLU(inplace=True))
        self.bbox_layer = nn.Conv2d(head_channels, num_priors * 4, 3, padding=1)
        self.conf_layer = nn.Conv2d(head_channels, num_priors * num_classes, 3, padding=1)
        self.mask_layer = nn.Conv2d(head_channels, num_priors * mask_dim, 3, padding=1)

    @staticmethod
    def _flat(t: torch.Tensor, k: int) -> torch.Tensor:
        t = t.permute(0, 2, 3, 1)
        if is_exporting():
            return t.reshape(1, -1, k)
        return t.reshape(t.shape[0], -1, k)

    def forward(self, x):
        x = self.upfeature(x)
        loc = self._flat(self.bbox_layer(x), 4)
        conf = self._flat(self.conf_layer(x), self.num_classes)
        mask = torch.tanh(self._flat(self.mask_layer(x), self.mask_dim))
        return loc, conf, mask


class FastMaskIoUNet(nn.Module):
    def __init__(self, channels: Sequence[int], num_classes: int):
        super().__init__()
        layers: List[nn.Module] = []
        cin = 1
        for c in channels:
            layers += [nn.Conv2d(cin, c, 3, stride=2), nn.ReLU(inplace=True)]
            cin = c
        layers += [nn.Conv2d(cin, num_classes - 1, 1), nn.ReLU(inplace=True)]
        self.maskiou_net = nn.Sequential(*layers)

    def forward(self, x):
        x = self.maskiou_net(x)
        x = F.max_pool2d(x, kernel_size=_size(x))
        return x.flatten(1)


# ----------------------------------------------------------------------------- Yolact

class Yolact(nn.Module):
    def __init__(self, cfg: YolactConfig):
        super().__init__()
        self.cfg = cfg
        self.backbone = ResNetBackbone(cfg)
        c = self.backbone.channels
        self.fpn = FPN([c[1], c[2], c[3]], cfg.fpn_features, cfg.num_downsample)
        self.proto_net = make_proto_net(cfg.fpn_features, cfg.proto_channels, cfg.mask_dim)
        self.prediction_layers = nn.ModuleList([PredictionModule(
            cfg.fpn_features, cfg.head_channels, cfg.num_priors_per_loc, cfg.num_classes,
            cfg.mask_dim)])
        self.semantic_seg_conv = nn.Conv2d(cfg.fpn_features, cfg.num_classes - 1, 1)
        self.maskiou_net = FastMaskIoUNet(cfg.maskiou_channels, cfg.num_classes)
        self._priors_cache: Dict[tuple, torch.Tensor] = {}
        self.init_weights()

    # -- init
    def init_weights(self):
        """Backbone: He init (no pretrained weights here), BN = identity, DCN offsets zero (as
        official DCN).  Everything else: xavier uniform, zero bias (official), with the conf
        layer's bias giving background probability cfg.init_bg_prob (official focal-loss
        derivation for softmax: x_0 = log((1-pi)/pi), x_c = -log(C-1), pi = 1 - bg prob)."""
        for m in self.backbone.modules():
            if isinstance(m, nn.Conv2d) and not _is_offset_conv(self.backbone, m):
                nn.init.kaiming_normal_(m.weight, mode="fan_out", nonlinearity="relu")
            elif isinstance(m, nn.BatchNorm2d):
                nn.init.ones_(m.weight)
                nn.init.zeros_(m.bias)
            elif isinstance(m, DCN):
                nn.init.kaiming_normal_(m.weight, mode="fan_out", nonlinearity="relu")
                nn.init.zeros_(m.bias)
                nn.init.zeros_(m.conv_offset_mask.weight)
                nn.init.zeros_(m.conv_offset_mask.bias)
        # zero-init the last BN of each residual branch (stable from-scratch training)
        for m in self.backbone.modules():
            if isinstance(m, Bottleneck):
                nn.init.zeros_(m.bn3.weight)
            elif isinstance(m, BasicBlock):
                nn.init.zeros_(m.bn2.weight)
        for name, m in self.named_modules():
            if name.startswith("backbone"):
                continue
            if isinstance(m, nn.Conv2d):
                nn.init.xavier_uniform_(m.weight)
                if m.bias is not None:
                    nn.init.zeros_(m.bias)
        pi = self.cfg.init_bg_prob
        if pi is not None:
            C = self.cfg.num_classes
            b = self.prediction_layers[0].conf_layer.bias.data.view(-1, C)
            b[:, 0] = math.log(pi / (1.0 - pi))
            b[:, 1:] = -math.log(C - 1)

    # -- priors
    def priors(self, h: int, w: int, device=None) -> torch.Tensor:
        key = (h, w)
        if key not in self._priors_cache:
            self._priors_cache[key] = priors_for_config(self.cfg, h, w)
        p = self._priors_cache[key]
        return p if device is None else p.to(device)

    # -- forward
    def forward(self, x: torch.Tensor) -> Dict[str, torch.Tensor]:
        h, w = int(x.shape[2]), int(x.shape[3])
        c = self.backbone(x)
        outs = self.fpn([c[1], c[2], c[3]])
        proto = F.relu(self.proto_net(outs[0])).permute(0, 2, 3, 1).contiguous()
        head = self.prediction_layers[0]
        locs, confs, masks = [], [], []
        for o in outs:
            l, cf, m = head(o)
            locs.append(l)
            confs.append(cf)
            masks.append(m)
        out = {"loc": torch.cat(locs, 1), "conf": torch.cat(confs, 1),
               "mask": torch.cat(masks, 1), "proto": proto}
        if not is_exporting():
            out["priors"] = self.priors(h, w, x.device)
        if self.training:
            out["segm"] = self.semantic_seg_conv(outs[0])
        else:
            out["conf"] = F.softmax(out["conf"], -1)
        return out

    # -- weights
    def load_state_dict_checked(self, sd: Dict[str, torch.Tensor]):
        """load_state_dict(strict) with a readable message on missing / unexpected / shapes."""
        own = self.state_dict()
        missing = [k for k in own if k not in sd]
        unexpected = [k for k in sd if k not in own]
        bad = [k for k in own if k in sd and tuple(own[k].shape) != tuple(sd[k].shape)]
        if missing or unexpected or bad:
            msg = []
            if missing:
                msg.append(f"missing {len(missing)} (e.g. {missing[:3]})")
            if unexpected:
                msg.append(f"unexpected {len(unexpected)} (e.g. {unexpected[:3]})")
            if bad:
                msg.append("shape mismatch " + ", ".join(
                    f"{k}: {tuple(sd[k].shape)} vs {tuple(own[k].shape)}" for k in bad[:3]))
            raise ValueError("state dict does not fit the model: " + "; ".join(msg))
        self.load_state_dict(sd, strict=True)


def _is_offset_conv(backbone: nn.Module, m: nn.Module) -> bool:
    for d in backbone.modules():
        if isinstance(d, DCN) and d.conv_offset_mask is m:
            return True
    return False


def build_model(name_or_cfg="yolact_plus_resnet18_light", **overrides) -> Yolact:
    cfg = name_or_cfg if isinstance(name_or_cfg, YolactConfig) else get_config(name_or_cfg,
                                                                               **overrides)
    return Yolact(cfg)


# ----------------------------------------------------------------------------- FLOPs

def count_macs(model: Yolact, h: int = None, w: int = None) -> Dict[str, float]:
    """Multiply-accumulates of one forward pass of the inference graph (loc/conf/mask/proto;
    semantic_seg_conv excluded), by module group; DCN counted as its conv + offset conv +
    bilinear sampling (4 MACs per sampled value)."""
    h = h or model.cfg.input_size
    w = w or model.cfg.input_size
    macs: Dict[str, float] = {}
    hooks = []

    def group(name):
        return name.split(".")[0]

    def conv_hook(name):
        def f(m, inp, out):
            k = m.weight.shape[1] * m.weight.shape[2] * m.weight.shape[3]
            macs[group(name)] = macs.get(group(name), 0.0) + out.numel() * k
        return f

    def dcn_hook(name):
        def f(m, inp, out):
            cin = m.in_channels
            kk = m.kernel_size ** 2
            n = out.numel() * cin * kk + out.shape[2] * out.shape[3] * cin * kk * 4
            macs[group(name)] = macs.get(group(name), 0.0) + n
        return f

    for name, m in model.named_modules():
        if name.startswith("maskiou_net") or name.startswith("semantic_seg_conv"):
            continue
        if isinstance(m, nn.Conv2d):
            hooks.append(m.register_forward_hook(conv_hook(name)))
        elif isinstance(m, DCN):
            hooks.append(m.register_forward_hook(dcn_hook(name)))
    was = model.training
    model.eval()
    with torch.no_grad():
        model(torch.zeros(1, 3, h, w))
    model.train(was)
    for hk in hooks:
        hk.remove()
    macs["total"] = sum(macs.values())
    return macs


def count_params(model: nn.Module, inference_only: bool = True) -> int:
    n = 0
    for name, p in model.named_parameters():
        if inference_only and name.startswith("semantic_seg_conv"):
            continue
        n += p.numel()
    return n


if __name__ == "__main__":
    import argparse
    import time
    ap = argparse.ArgumentParser(description="print shapes, MACs and parameters of a config")
    ap.add_argument("--config", default="yolact_plus_resnet18_light")
    ap.add_argument("--num-classes", type=int, default=None)
    ap.add_argument("--time", action="store_true", help="also time the eval forward (2 threads)")
    a = ap.parse_args()
    torch.set_num_threads(2)
    ov = {} if a.num_classes is None else {"num_classes": a.num_classes}
    net = build_model(a.config, **ov).eval()
    s = net.cfg.input_size
    with torch.no_grad():
        o = net(torch.zeros(1, 3, s, s))
    for k, v in o.items():
        print(f"{k:7s} {list(v.shape)}")
    m = count_macs(net)
    print("DCN:", sorted(net.backbone.dcn))
    print("GMACs:", {k: round(v / 1e9, 3) for k, v in m.items()})
    print(f"GFLOPs (2 x MACs): {2 * m['total'] / 1e9:.3f}")
    print(f"params (inference): {count_params(net) / 1e6:.3f} M; all: "
          f"{count_params(net, False) / 1e6:.3f} M")
    if a.time:
        x = torch.zeros(1, 3, s, s)
        with torch.no_grad():
            for _ in range(2):
                net(x)
            t = []
            for _ in range(5):
                t0 = time.perf_counter()
                net(x)
                t.append(time.perf_counter() - t0)
        print(f"PyTorch eval forward, 2 threads: median {1000 * sorted(t)[2]:.1f} ms")
