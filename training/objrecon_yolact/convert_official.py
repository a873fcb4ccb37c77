"""Convert an official YOLACT++ checkpoint (dbolya/yolact) into a ``.yolact`` model file.

    /usr/bin/python3 -m objrecon_yolact.convert_official \
        --weights yolact_plus_resnet50_54_800000.pth --out yolact_plus_resnet50_coco.yolact \
        [--input-size 550] [--check-cv2]

The state dict of the official ``Yolact`` module maps one to one onto ours (same names and
shapes).  The architecture is read from the weights themselves: the ResNet depth (number of
blocks per stage, Bottleneck or BasicBlock), where the DCNs are (``conv_offset_mask`` keys), the
FPN / protonet / head widths, the number of classes (81 for COCO, names from the official
COCO_CLASSES, class ids 1..80).

Official ResNet models take RGB planes (``resnet_transform.channel_order = 'RGB'``: the image
is normalised with the BGR means/stds, then reordered to RGB).  The converter folds that
reorder into ``backbone.conv1.weight`` (input channels reversed), so the converted file takes
the same BGR input as every other objrecon model (metadata ``"channel_order": "BGR"``).
Only YOLACT++ checkpoints (``maskiou_net`` present) are accepted.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from collections import OrderedDict
from typing import Dict, Optional

import torch

from .config import COCO_CLASSES, YolactConfig, default_class_names
from .export import compare_cv2, export_model
from .model import Yolact


class ConversionError(ValueError):
    pass


def clean_state_dict(sd: Dict[str, torch.Tensor], num_downsample: int = 2) -> "OrderedDict":
    """As the official Yolact.load_weights: drop legacy ``backbone.layer*`` keys and FPN
    downsample layers beyond num_downsample; strip a DataParallel ``module.`` prefix."""
    out = OrderedDict()
    for k, v in sd.items():
        if k.startswith("module."):
            k = k[len("module."):]
        if k.startswith("backbone.layer") and not k.startswith("backbone.layers"):
            continue
        if k.startswith("fpn.downsample_layers."):
            if int(k.split(".")[2]) >= num_downsample:
                continue
        out[k] = v
    return out


def infer_config(sd: Dict[str, torch.Tensor], input_size: int = 550,
                 class_names=None, class_ids=None) -> YolactConfig:
    if not any(k.startswith("maskiou_net.") for k in sd):
        raise ConversionError("not a YOLACT++ checkpoint (no maskiou_net.* weights)")
    for need in ("backbone.conv1.weight", "proto_net.0.weight", "fpn.lat_layers.0.weight",
                 "prediction_layers.0.conf_layer.weight", "prediction_layers.0.upfeature.0.weight"):
        if need not in sd:
            raise ConversionError(f"not an official YOLACT state dict (no {need})")
    blocks = {}
    for k in sd:
        m = re.match(r"backbone\.layers\.(\d+)\.(\d+)\.", k)
        if m:
            s, b = int(m.group(1)), int(m.group(2))
            blocks[s] = max(blocks.get(s, -1), b)
    if sorted(blocks) != [0, 1, 2, 3]:
        raise ConversionError(f"expected 4 ResNet stages, found {sorted(blocks)}")
    layers = tuple(blocks[s] + 1 for s in range(4))
    bottleneck = "backbone.layers.0.0.conv3.weight" in sd
    dcn = sorted(m.group(1) for k in sd
                 for m in [re.match(r"backbone\.layers\.(\d+\.\d+\.conv\d)\.conv_offset_mask\.weight$", k)]
                 if m)
    stem = int(sd["backbone.conv1.weight"].shape[0])
    fpn = int(sd["fpn.lat_layers.0.weight"].shape[0])
    proto = int(sd["proto_net.0.weight"].shape[0])
    mask_dim = int(sd["proto_net.10.weight"].shape[0])
    head = int(sd["prediction_layers.0.upfeature.0.weight"].shape[0])
    nbox = int(sd["prediction_layers.0.bbox_layer.weight"].shape[0])
    if nbox % 4:
        raise ConversionError("bbox_layer output is not a multiple of 4")
    npri = nbox // 4
    if npri != 9:
        raise ConversionError(f"{npri} anchors per location; YOLACT++ has 9 (3 scales x 3 ratios)")
    nconf = int(sd["prediction_layers.0.conf_layer.weight"].shape[0])
    num_classes = nconf // npri
    nds = len({k.split(".")[2] for k in sd if k.startswith("fpn.downsample_layers.")})
    mi = sorted({int(k.split(".")[2]) for k in sd if k.startswith("maskiou_net.maskiou_net.")})
    mi_ch = tuple(int(sd[f"maskiou_net.maskiou_net.{i}.weight"].shape[0]) for i in mi[:-1])
    if class_names is None:
        class_names = default_class_names(num_classes)
    if bottleneck:
        depth = {(3, 4, 23, 3): "resnet101", (3, 4, 6, 3): "resnet50"}.get(layers, "resnet")
    else:
        depth = {(2, 2, 2, 2): "resnet18", (3, 4, 6, 3): "resnet34"}.get(layers, "resnet")
    return YolactConfig(
        name=f"yolact_plus_{depth}" + ("" if stem == 64 else f"_w{stem / 64:g}"),
        block="bottleneck" if bottleneck else "basic", layers=layers, width=stem / 64.0,
        dcn_layers=(0, 0, 0, 0), dcn_explicit=tuple(dcn), fpn_features=fpn, num_downsample=nds,
        proto_channels=proto, head_channels=head, mask_dim=mask_dim, maskiou_channels=mi_ch,
        num_classes=num_classes, class_names=tuple(class_names),
        class_ids=None if class_ids is None else tuple(class_ids),
        input_size=input_size, init_bg_prob=None)


def convert_state_dict(sd: Dict[str, torch.Tensor], input_size: int = 550,
                       class_names=None, class_ids=None, fold_rgb: bool = True) -> Yolact:
    """Official state dict -> our Yolact (eval mode), RGB order folded into conv1."""
    sd = clean_state_dict(sd)
    cfg = infer_config(sd, input_size, class_names, class_ids)
    net = Yolact(cfg)
    own = net.state_dict()
    sd = OrderedDict((k, v.float() if v.is_floating_point() else v) for k, v in sd.items())
    for k, v in own.items():           # checkpoints from torch < 0.4.1 lack num_batches_tracked
        if k.endswith("num_batches_tracked") and k not in sd:
            sd[k] = torch.zeros_like(v)
    if fold_rgb:
        sd["backbone.conv1.weight"] = sd["backbone.conv1.weight"][:, [2, 1, 0]].clone()
    try:
        net.load_state_dict_checked(sd)
    except ValueError as e:
        raise ConversionError(str(e)) from None
    return net.eval()


def load_official(path: str):
    obj = torch.load(path, map_location="cpu")
    if isinstance(obj, dict) and "model" in obj and isinstance(obj["model"], dict):
        obj = obj["model"]
    if not isinstance(obj, dict) or not all(isinstance(v, torch.Tensor) for v in obj.values()):
        raise ConversionError(f"{path}: not a state dict")
    return obj


def main(argv=None):
    ap = argparse.ArgumentParser(description="official YOLACT++ .pth -> objrecon .yolact")
    ap.add_argument("--weights", required=True, help="e.g. yolact_plus_resnet50_54_800000.pth")
    ap.add_argument("--out", required=True)
    ap.add_argument("--input-size", type=int, default=550)
    ap.add_argument("--check-cv2", action="store_true",
                    help="load the result with cv2.dnn (numpy DCN) and compare with PyTorch")
    a = ap.parse_args(argv)
    torch.set_num_threads(2)
    try:
        net = convert_state_dict(load_official(a.weights), a.input_size)
    except (ConversionError, OSError, RuntimeError) as e:
        print(f"error: {a.weights}: {e}", file=sys.stderr)
        return 1
    prov = {"source": os.path.basename(a.weights), "converted_from": "dbolya/yolact official",
            "rgb_folded_into_conv1": True, "dcn": sorted(net.backbone.dcn)}
    mf = export_model(net, a.out, prov)
    print(f"wrote {a.out}: {net.cfg.name}, {net.cfg.num_classes} classes, "
          f"{net.cfg.input_size}x{net.cfg.input_size}, {len(net.backbone.dcn)} DCNs")
    if a.check_cv2:
        err = compare_cv2(net, mf)
        print("cv2.dnn vs PyTorch max abs diff:", err)
    return 0


if __name__ == "__main__":
    sys.exit(main())
