"""Configurations of the YOLACT++ variants (docs/yolact.md).

A config is a plain dataclass; `get_config(name, **overrides)` returns a fresh copy.  The three
named configs are

- ``yolact_plus_resnet101``: the official ``yolact_plus_base`` (R-101, DCN [0, 4, 23, 3],
  interval 3, 550x550, 256-channel FPN / protonet / head);
- ``yolact_plus_resnet50``: the official ``yolact_plus_resnet50`` (R-50, DCN [0, 4, 6, 3] with
  the official interval 1 of ``resnet50_dcnv2_backbone``, 550x550);
- ``yolact_plus_resnet18_light``: the shipped model (ResNet-18 BasicBlocks at width 0.5, i.e.
  32-64-128-256 channels, DCN on every third 3x3 conv of C3-C5; 64-channel FPN, 32-channel
  protonet and head; 320x320 input: 1.64 GMACs, 3.49 M parameters).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

# YCB-Video classes, the sorted folders of models/ (class_id = index + 1, as in label.png).
YCBV_CLASSES: Tuple[str, ...] = (
    "002_master_chef_can", "003_cracker_box", "004_sugar_box", "005_tomato_soup_can",
    "006_mustard_bottle", "007_tuna_fish_can", "008_pudding_box", "009_gelatin_box",
    "010_potted_meat_can", "011_banana", "019_pitcher_base", "021_bleach_cleanser",
    "024_bowl", "025_mug", "035_power_drill", "036_wood_block", "037_scissors",
    "040_large_marker", "051_large_clamp", "052_extra_large_clamp", "061_foam_brick",
)

COCO_CLASSES: Tuple[str, ...] = (
    "person", "bicycle", "car", "motorcycle", "airplane", "bus", "train", "truck", "boat",
    "traffic light", "fire hydrant", "stop sign", "parking meter", "bench", "bird", "cat",
    "dog", "horse", "sheep", "cow", "elephant", "bear", "zebra", "giraffe", "backpack",
    "umbrella", "handbag", "tie", "suitcase", "frisbee", "skis", "snowboard", "sports ball",
    "kite", "baseball bat", "baseball glove", "skateboard", "surfboard", "tennis racket",
    "bottle", "wine glass", "cup", "fork", "knife", "spoon", "bowl", "banana", "apple",
    "sandwich", "orange", "broccoli", "carrot", "hot dog", "pizza", "donut", "cake",
    "chair", "couch", "potted plant", "bed", "dining table", "toilet", "tv", "laptop",
    "mouse", "remote", "keyboard", "cell phone", "microwave", "oven", "toaster", "sink",
    "refrigerator", "book", "clock", "vase", "scissors", "teddy bear", "hair drier",
    "toothbrush",
)

MEANS_BGR = (103.94, 116.78, 123.68)
STD_BGR = (57.38, 57.12, 58.40)

BASE_SCALES = (24, 48, 96, 192, 384)  # P3..P7 at 550x550


def official_scales(input_size: int = 550) -> List[List[float]]:
    """i * 2^(j/3), j = 0..2, over the base sizes, scaled by input_size / 550 (pixels)."""
    f = input_size / 550.0
    return [[i * 2 ** (j / 3.0) * f for j in range(3)] for i in BASE_SCALES]


@dataclass
class YolactConfig:
    name: str
    # backbone
    block: str = "bottleneck"            # "bottleneck" (R-50/101) or "basic" (R-18/34)
    layers: Tuple[int, ...] = (3, 4, 23, 3)
    width: float = 1.0                   # channel width factor of the backbone (stem 64*width)
    dcn_layers: Tuple[int, ...] = (0, 4, 23, 3)  # bottleneck: official meaning (last n blocks)
    dcn_interval: int = 3
    # for "basic": the stages (0-based, 1..3 = C3..C5) whose 3x3 convs get the every-third rule
    dcn_stages: Tuple[int, ...] = (1, 2, 3)
    # explicit DCN placement, overrides the rules: "stage.block.conv" strings, e.g. "1.0.conv2"
    # (the converter infers it from an official state dict)
    dcn_explicit: Optional[Tuple[str, ...]] = None
    # neck / heads
    fpn_features: int = 256
    num_downsample: int = 2
    proto_channels: int = 256
    head_channels: int = 256             # extra_head_net (upfeature) width
    mask_dim: int = 32
    num_priors_per_loc: int = 9
    aspect_ratios: Tuple[float, ...] = (1.0, 0.5, 2.0)
    pred_scales: Optional[List[List[float]]] = None  # pixels at input size; None -> official scaled
    maskiou_channels: Tuple[int, ...] = (8, 16, 32, 64, 128)
    # data
    num_classes: int = 22                # including background
    class_names: Tuple[str, ...] = YCBV_CLASSES
    class_ids: Optional[Tuple[int, ...]] = None  # None -> 1..num_classes-1
    input_size: int = 550                # square input W = H
    mean_bgr: Tuple[float, ...] = MEANS_BGR
    std_bgr: Tuple[float, ...] = STD_BGR
    # post-processing (official)
    conf_thresh: float = 0.05
    nms_thresh: float = 0.5
    nms_top_k: int = 200
    max_num_detections: int = 100
    rescore_mask: bool = True
    # initial background probability of the conf layer (bias init), None -> zero bias
    init_bg_prob: Optional[float] = 0.99

    def __post_init__(self):
        if self.pred_scales is None:
            self.pred_scales = official_scales(self.input_size)
        if len(self.class_names) != self.num_classes - 1:
            raise ValueError(f"{self.name}: {len(self.class_names)} class names for "
                             f"num_classes={self.num_classes} (background included)")
        if self.class_ids is None:
            self.class_ids = tuple(range(1, self.num_classes))
        if len(self.class_ids) != self.num_classes - 1:
            raise ValueError("class_ids must have num_classes - 1 entries")
        self.layers = tuple(self.layers)
        self.dcn_layers = tuple(self.dcn_layers)
        self.num_priors_per_loc = len(self.aspect_ratios) * len(self.pred_scales[0])

    @property
    def max_size(self) -> int:
        return self.input_size

    def copy(self, **overrides) -> "YolactConfig":
        d = dataclasses.asdict(self)
        d.update(overrides)
        if "input_size" in overrides and "pred_scales" not in overrides:
            d["pred_scales"] = None
        if "num_classes" in overrides and "class_names" not in overrides:
            d["class_names"] = default_class_names(overrides["num_classes"])
            d["class_ids"] = None
        if "class_names" in overrides and "class_ids" not in overrides:
            d["class_ids"] = None
        for k in ("layers", "dcn_layers", "dcn_stages", "aspect_ratios", "maskiou_channels",
                  "class_names", "mean_bgr", "std_bgr"):
            d[k] = tuple(d[k])
        for k in ("class_ids", "dcn_explicit"):
            if d[k] is not None:
                d[k] = tuple(d[k])
        return YolactConfig(**d)

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        for k, v in d.items():
            if isinstance(v, tuple):
                d[k] = list(v)
        return d

    @staticmethod
    def from_dict(d: dict) -> "YolactConfig":
        known = {f.name for f in dataclasses.fields(YolactConfig)}
        d = {k: v for k, v in d.items() if k in known}
        for k in ("layers", "dcn_layers", "dcn_stages", "aspect_ratios", "maskiou_channels",
                  "class_names", "mean_bgr", "std_bgr", "class_ids", "dcn_explicit"):
            if k in d and d[k] is not None:
                d[k] = tuple(d[k])
        return YolactConfig(**d)


def default_class_names(num_classes: int) -> Tuple[str, ...]:
    if num_classes == len(YCBV_CLASSES) + 1:
        return YCBV_CLASSES
    if num_classes == len(COCO_CLASSES) + 1:
        return COCO_CLASSES
    return tuple(f"class_{i}" for i in range(1, num_classes))


_CONFIGS = {
    "yolact_plus_resnet101": dict(
        block="bottleneck", layers=(3, 4, 23, 3), dcn_layers=(0, 4, 23, 3), dcn_interval=3,
        input_size=550),
    # The official yolact_plus_resnet50 uses resnet50_dcnv2_backbone, whose args carry no
    # interval: dcn_interval = 1, a DCN in every block of C3-C5 (13 DCNs).  That is the layout
    # of yolact_plus_resnet50_54_800000.pth, so it is kept here (docs/yolact.md, refined).
    "yolact_plus_resnet50": dict(
        block="bottleneck", layers=(3, 4, 6, 3), dcn_layers=(0, 4, 6, 3), dcn_interval=1,
        input_size=550),
    "yolact_plus_resnet18_light": dict(
        block="basic", layers=(2, 2, 2, 2), width=0.5, dcn_layers=(0, 0, 0, 0),
        dcn_stages=(1, 2, 3), fpn_features=64, proto_channels=32, head_channels=32,
        input_size=320),
}

CONFIG_NAMES = tuple(_CONFIGS)


def get_config(name: str, **overrides) -> YolactConfig:
    if name not in _CONFIGS:
        raise KeyError(f"unknown config {name!r}; known: {', '.join(_CONFIGS)}")
    d = dict(_CONFIGS[name])
    d.update(overrides)
    if "num_classes" in overrides and "class_names" not in overrides:
        d["class_names"] = default_class_names(overrides["num_classes"])
    return YolactConfig(name=name, **d)
