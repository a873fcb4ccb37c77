"""The learned-VJTR network: a fully convolutional residual hourglass built from the blocks of
the paper's Table 1 (ResNet basic blocks for the 18/34-layer patterns, 1x1-3x3-1x1 bottlenecks
with expansion 4 for the 50/152-layer patterns), narrow enough for real time on a CPU.

  stem 3x3/2 + max-pool 3x3/2 (the paper's conv1 + pooling) -> stages at 1/4, 1/8, 1/16, 1/32
  of the crop (widths w, 2w, 4w, 8w; times 4 for bottlenecks)
  -> top-down path (1x1 laterals to 2w, nearest x2 up-sampling, sums) down to the stem's 1/2
  -> bilinear x2 to full resolution -> head on [features, input] (1x1 to w, then 3x3)
  -> (delta, confidence logit)
Output (B, 2, N, N): channel 0 = D + delta (the corrected relative depth; D is the input's depth
channel), channel 1 = sigmoid(confidence logit).
"""
from dataclasses import asdict, dataclass

import torch
import torch.nn as nn
import torch.nn.functional as F

PATTERNS = {  # layers -> (block, repeats per stage); Table 1 is the 152-layer bottleneck pattern
    18: ("basic", (2, 2, 2, 2)),
    34: ("basic", (3, 4, 6, 3)),
    50: ("bottleneck", (3, 4, 6, 3)),
    152: ("bottleneck", (3, 8, 36, 3)),
}


@dataclass
class NetConfig:
    depth: int = 18           # 18 | 34 | 50 | 152
    width: int = 8            # stage-1 width (Table 1 uses 64; narrow for real time)
    in_channels: int = 7      # len(crops.COMBOS[combo])
    depth_index: int = 3      # index of the D channel within the selected input channels
    size: int = 64            # crop side N

    def validate(self):
        if self.depth not in PATTERNS:
            raise ValueError(f"depth {self.depth}: expected one of {sorted(PATTERNS)}")
        if self.width < 2 or self.in_channels < 1 or not 0 <= self.depth_index < self.in_channels:
            raise ValueError("bad width / channels")
        if self.size % 32:
            raise ValueError("size must be a multiple of 32")

    def to_dict(self):
        return asdict(self)


def conv_bn(cin, cout, k, stride=1):
    return nn.Sequential(nn.Conv2d(cin, cout, k, stride, k // 2, bias=False), nn.BatchNorm2d(cout))


class Basic(nn.Module):
    expansion = 1

    def __init__(self, cin, width, stride):
        super().__init__()
        self.a = conv_bn(cin, width, 3, stride)
        self.b = conv_bn(width, width, 3)
        self.skip = conv_bn(cin, width, 1, stride) if stride != 1 or cin != width else None

    def forward(self, x):
        y = self.b(F.relu(self.a(x)))
        return F.relu(y + (x if self.skip is None else self.skip(x)))


class Bottleneck(nn.Module):
    expansion = 4

    def __init__(self, cin, width, stride):
        super().__init__()
        cout = width * 4
        self.a = conv_bn(cin, width, 1)
        self.b = conv_bn(width, width, 3, stride)
        self.c = conv_bn(width, cout, 1)
        self.skip = conv_bn(cin, cout, 1, stride) if stride != 1 or cin != cout else None

    def forward(self, x):
        y = self.c(F.relu(self.b(F.relu(self.a(x)))))
        return F.relu(y + (x if self.skip is None else self.skip(x)))


class VjtrNet(nn.Module):
    def __init__(self, cfg: NetConfig):
        super().__init__()
        cfg.validate()
        self.cfg = cfg
        kind, reps = PATTERNS[cfg.depth]
        block = Basic if kind == "basic" else Bottleneck
        w = cfg.width
        self.stem = nn.Sequential(conv_bn(cfg.in_channels, w, 3, 2), nn.ReLU())
        self.pool = nn.MaxPool2d(3, 2, 1)
        stages, outs, cin = [], [w], w
        for s, n in enumerate(reps):
            width = w << s
            layers = []
            for i in range(n):
                layers.append(block(cin, width, 2 if (i == 0 and s > 0) else 1))
                cin = width * block.expansion
            stages.append(nn.Sequential(*layers))
            outs.append(cin)
        self.stages = nn.ModuleList(stages)
        self.lateral = nn.ModuleList([nn.Conv2d(c, w * 2, 1) for c in outs])
        self.head = nn.Sequential(nn.Conv2d(w * 2 + cfg.in_channels, w, 1), nn.ReLU(),
                                  nn.Conv2d(w, 2, 3, 1, 1))

    def _raw(self, x):
        y = self.stem(x)
        feats = [y]
        y = self.pool(y)
        for st in self.stages:
            y = st(y)
            feats.append(y)
        top = self.lateral[-1](feats[-1])
        for i in range(len(feats) - 2, -1, -1):
            top = F.interpolate(top, scale_factor=2.0, mode="nearest") + self.lateral[i](feats[i])
        top = F.interpolate(top, scale_factor=2.0, mode="bilinear", align_corners=False)
        o = self.head(torch.cat([F.relu(top), x], 1))
        k = self.cfg.depth_index
        return x[:, k:k + 1] + o[:, 0:1], o[:, 1:2]

    def forward(self, x):
        """(B, C, N, N) -> (B, 2, N, N): corrected relative depth, confidence in [0, 1]."""
        r, logit = self._raw(x)
        return torch.cat([r, torch.sigmoid(logit)], 1)

    def forward_logits(self, x):
        """(corrected relative depth, confidence logit), each (B, N, N), for training."""
        r, logit = self._raw(x)
        return r[:, 0], logit[:, 0]


def param_count(net):
    return sum(p.numel() for p in net.parameters())
