"""Export a Yolact model to the ``.yolact`` container (docs/yolact.md).

    /usr/bin/python3 -m objrecon_yolact.export --checkpoint CKPT --out model.yolact
    /usr/bin/python3 -m objrecon_yolact.export --state-dict SD.pth --config yolact_plus_resnet18_light \
        [--num-classes 22] --out model.yolact

A checkpoint is a dict holding the state dict under "model" (or "state_dict" / "model_state"),
and preferably the config under "config" (``YolactConfig.to_dict()``, or a config name); a bare
state dict (name -> tensor) is accepted with --config.  The exported graphs:

- main: input ``input`` [1, 3, H, W] -> ``loc`` [1, N, 4], ``conf`` [1, N, C] (softmax),
  ``mask`` [1, N, 32] (tanh), ``proto`` [1, Hp, Wp, 32] (ReLU); static shapes, opset 11;
  DCN as ``objrecon::DeformConv2d`` (x, offset_mask raw, weight, bias; stride/padding/dilation);
- mask-IoU: ``masks`` [M, 1, Hp, Wp] (M dynamic) -> ``maskiou`` [M, C-1].
"""

from __future__ import annotations

import argparse
import copy
import datetime
import io
import json
import os
import sys
import tempfile
import warnings
from typing import Dict, Optional, Tuple

import numpy as np
import onnx
import torch
import torch.nn as nn

from . import modelfile
from .config import YolactConfig, get_config
from .dcn import DCN, deform_conv2d_np, export_mode
from .model import Yolact
from .priors import priors_metadata, proto_size

OPSET = 11
CUSTOM_DOMAIN = "objrecon"


class _Main(nn.Module):
    def __init__(self, net: Yolact):
        super().__init__()
        self.net = net

    def forward(self, x):
        o = self.net(x)
        return o["loc"], o["conf"], o["mask"], o["proto"]


def _to_onnx(module: nn.Module, args, input_names, output_names, dynamic_axes=None) -> onnx.ModelProto:
    buf = io.BytesIO()
    # eval() on the wrapper itself: torch.onnx.export restores the wrapper's own mode on all
    # children afterwards, and a fresh wrapper is in train mode (BN statistics would update)
    module.eval()
    with export_mode(True), torch.no_grad(), warnings.catch_warnings():
        # static shapes are intended (TracerWarning), the custom node has no torch shape
        # inference (its shapes are set afterwards), g.op deprecation of torch 1.13
        warnings.simplefilter("ignore")
        torch.onnx.export(module, args, buf, opset_version=OPSET, input_names=input_names,
                          output_names=output_names, dynamic_axes=dynamic_axes,
                          do_constant_folding=True, training=torch.onnx.TrainingMode.EVAL,
                          custom_opsets={CUSTOM_DOMAIN: 1})
    return onnx.load_from_string(buf.getvalue())


def fold_identities(model: onnx.ModelProto) -> int:
    """Remove Identity nodes.  An Identity on an initializer becomes a copy of that
    initializer under the Identity's output name (torch's exporter deduplicates equal
    initializers, e.g. zero biases, and re-creates them through Identity nodes); any other
    Identity is bypassed.  Then every initializer feeds exactly one node input (shared
    initializers are copied): OpenCV's DNN fuses layers by editing their weights in place,
    which corrupts a second layer that shares the same tensor.  Returns the number of
    Identity nodes removed; unused initializers are dropped."""
    g = model.graph
    inits = {t.name: t for t in g.initializer}
    outputs = {o.name for o in g.output}
    removed = 0
    for node in [n for n in g.node if n.op_type == "Identity"]:
        src, dst = node.input[0], node.output[0]
        if src in inits:
            t = onnx.TensorProto()
            t.CopyFrom(inits[src])
            t.name = dst
            g.initializer.append(t)
            inits[dst] = t
        elif dst in outputs:
            for n in g.node:
                if n is node:
                    continue
                for i, o in enumerate(n.output):
                    if o == src:
                        n.output[i] = dst
                for i, inp in enumerate(n.input):
                    if inp == src:
                        n.input[i] = dst
        else:
            for n in g.node:
                for i, inp in enumerate(n.input):
                    if inp == dst:
                        n.input[i] = src
        g.node.remove(node)
        removed += 1
    # one consumer per initializer
    seen = set()
    for n in g.node:
        for i, inp in enumerate(n.input):
            if inp not in inits:
                continue
            if inp in seen:
                k = 1
                while f"{inp}__{k}" in inits:
                    k += 1
                t = onnx.TensorProto()
                t.CopyFrom(inits[inp])
                t.name = f"{inp}__{k}"
                g.initializer.append(t)
                inits[t.name] = t
                n.input[i] = t.name
                seen.add(t.name)
            else:
                seen.add(inp)
    used = {i for n in g.node for i in n.input} | outputs
    keep = [t for t in g.initializer if t.name in used]
    if len(keep) != len(g.initializer):
        del g.initializer[:]
        g.initializer.extend(keep)
    names = used | {o for n in g.node for o in n.output}
    vi = [v for v in g.value_info if v.name in names]
    del g.value_info[:]
    g.value_info.extend(vi)
    return removed


def _set_output_shapes(model: onnx.ModelProto, shapes: Dict[str, list]):
    """Static (int) or symbolic (str) dims on the graph outputs (OpenCV needs them)."""
    for o in model.graph.output:
        if o.name not in shapes:
            continue
        dims = o.type.tensor_type.shape.dim
        del dims[:]
        for v in shapes[o.name]:
            d = dims.add()
            if isinstance(v, str):
                d.dim_param = v
            else:
                d.dim_value = int(v)


def _set_custom_shapes(model: onnx.ModelProto, dcn_shapes: list):
    """Give the DeformConv2d outputs (in graph order = execution order) their shapes
    (`onnx.shape_inference.infer_shapes` can then propagate them; not done here, it is slow
    on big graphs and OpenCV does its own shape inference)."""
    nodes = [n for n in model.graph.node if n.op_type == "DeformConv2d"]
    if len(nodes) != len(dcn_shapes):
        raise RuntimeError(f"{len(nodes)} DeformConv2d nodes, {len(dcn_shapes)} DCN calls")
    names = {n.output[0]: shp for n, shp in zip(nodes, dcn_shapes)}
    keep = [v for v in model.graph.value_info if v.name not in names]
    del model.graph.value_info[:]
    model.graph.value_info.extend(keep)
    for name, shp in names.items():
        model.graph.value_info.append(
            onnx.helper.make_tensor_value_info(name, onnx.TensorProto.FLOAT, list(shp)))


def _finish(model: onnx.ModelProto, doc: str, shapes: Optional[Dict[str, list]] = None,
            dcn_shapes: Optional[list] = None) -> bytes:
    fold_identities(model)
    if shapes:
        _set_output_shapes(model, shapes)
    if dcn_shapes is not None:
        _set_custom_shapes(model, dcn_shapes)
    model.doc_string = doc
    model.producer_name = "objrecon_yolact"
    if not any(o.domain == CUSTOM_DOMAIN for o in model.opset_import):
        op = model.opset_import.add()
        op.domain = CUSTOM_DOMAIN
        op.version = 1
    blob = model.SerializeToString()
    onnx.checker.check_model(blob)
    return blob


def fold_dcn_batchnorm(net: Yolact) -> Yolact:
    """A copy of net (eval) with each BatchNorm that follows a DCN folded into the DCN's
    weight and bias (torch's exporter folds Conv+BN itself, but not the custom node):
    y = s * (dcn(x) - mean) + beta, s = gamma / sqrt(var + eps), and dcn is linear in
    (weight, bias) per output channel."""
    from .model import BasicBlock, Bottleneck
    net = copy.deepcopy(net).eval()
    pairs = []
    for m in net.backbone.modules():
        if isinstance(m, Bottleneck):
            pairs.append((m, "conv2", "bn2"))
        elif isinstance(m, BasicBlock):
            pairs += [(m, "conv1", "bn1"), (m, "conv2", "bn2")]
    with torch.no_grad():
        for blk, cname, bname in pairs:
            conv, bn = getattr(blk, cname), getattr(blk, bname)
            if not isinstance(conv, DCN) or not isinstance(bn, nn.BatchNorm2d):
                continue
            sc = bn.weight / torch.sqrt(bn.running_var + bn.eps)
            conv.weight.mul_(sc.view(-1, 1, 1, 1))
            conv.bias.copy_((conv.bias - bn.running_mean) * sc + bn.bias)
            setattr(blk, bname, nn.Identity())
    return net


def export_main_onnx(net: Yolact) -> bytes:
    cfg = net.cfg
    net.eval()
    net = fold_dcn_batchnorm(net)
    x = torch.zeros(1, 3, cfg.input_size, cfg.input_size)
    dcn_shapes = []   # recorded while tracing (hooks fire then too)
    hooks = [m.register_forward_hook(lambda mod, i, o: dcn_shapes.append(
        [int(d) for d in o.shape])) for m in net.modules() if isinstance(m, DCN)]
    try:
        m = _to_onnx(_Main(net), (x,), ["input"], ["loc", "conf", "mask", "proto"])
    finally:
        for h in hooks:
            h.remove()
    assert not net.training
    n = priors_metadata(cfg)["num_priors"]
    hp, wp = proto_size(cfg.input_size, cfg.input_size)
    shapes = {"loc": [1, n, 4], "conf": [1, n, cfg.num_classes], "mask": [1, n, cfg.mask_dim],
              "proto": [1, hp, wp, cfg.mask_dim]}
    return _finish(m, f"objrecon YOLACT++ {cfg.name} main graph", shapes, dcn_shapes)


def export_maskiou_onnx(net: Yolact) -> bytes:
    cfg = net.cfg
    net.eval()
    hp, wp = proto_size(cfg.input_size, cfg.input_size)
    x = torch.zeros(2, 1, hp, wp)
    m = _to_onnx(net.maskiou_net, (x,), ["masks"], ["maskiou"],
                 dynamic_axes={"masks": {0: "M"}, "maskiou": {0: "M"}})
    return _finish(m, f"objrecon YOLACT++ {cfg.name} mask-IoU graph",
                   {"maskiou": ["M", cfg.num_classes - 1]})


def build_metadata(cfg: YolactConfig, provenance: Optional[dict] = None) -> dict:
    hp, wp = proto_size(cfg.input_size, cfg.input_size)
    prov = {"exported": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "exporter": "objrecon_yolact.export", "torch": torch.__version__}
    prov.update(provenance or {})
    return {
        "format": "objrecon-yolact", "version": 1,
        "config": cfg.name,
        "num_classes": cfg.num_classes,
        "class_names": list(cfg.class_names),
        "class_ids": [int(i) for i in cfg.class_ids],
        "input_width": cfg.input_size, "input_height": cfg.input_size,
        "mean_bgr": [float(v) for v in cfg.mean_bgr], "std_bgr": [float(v) for v in cfg.std_bgr],
        "channel_order": "BGR",
        "priors": priors_metadata(cfg),
        "variances": [0.1, 0.2],
        "mask_dim": cfg.mask_dim, "proto_height": hp, "proto_width": wp,
        "nms": {"conf_thresh": cfg.conf_thresh, "nms_thresh": cfg.nms_thresh,
                "top_k": cfg.nms_top_k, "max_num_detections": cfg.max_num_detections},
        "rescore_mask": bool(cfg.rescore_mask),
        "model_config": cfg.to_dict(),
        "provenance": prov,
    }


def export_model(net: Yolact, out_path: str, provenance: Optional[dict] = None) -> modelfile.ModelFile:
    was = net.training
    mf = modelfile.ModelFile(build_metadata(net.cfg, provenance), export_main_onnx(net),
                             export_maskiou_onnx(net))
    net.train(was)
    modelfile.save(out_path, mf)
    return mf


# ----------------------------------------------------------------------------- loading

def _extract_state_dict(obj) -> Tuple[Dict[str, torch.Tensor], Optional[object]]:
    if isinstance(obj, dict) and obj and all(isinstance(v, torch.Tensor) for v in obj.values()):
        return obj, None
    if isinstance(obj, dict):
        for k in ("model", "state_dict", "model_state", "net"):
            if k in obj and isinstance(obj[k], dict):
                return obj[k], obj.get("config", obj.get("cfg"))
    raise ValueError("checkpoint holds no state dict (expected a name -> tensor dict, or one "
                     "under 'model' / 'state_dict' / 'model_state')")


def config_from(obj, name: Optional[str] = None, num_classes: Optional[int] = None) -> YolactConfig:
    if isinstance(obj, YolactConfig):
        cfg = obj
    elif isinstance(obj, dict):
        cfg = YolactConfig.from_dict(obj)
    elif isinstance(obj, str):
        cfg = get_config(obj)
    elif name is not None:
        cfg = get_config(name)
    else:
        raise ValueError("no config in the checkpoint: pass --config")
    if num_classes is not None and num_classes != cfg.num_classes:
        cfg = cfg.copy(num_classes=num_classes)
    return cfg


def load_checkpoint(path: str, config: Optional[str] = None,
                    num_classes: Optional[int] = None) -> Yolact:
    obj = torch.load(path, map_location="cpu")
    sd, cfg_obj = _extract_state_dict(obj)
    sd = {k[7:] if k.startswith("module.") else k: v for k, v in sd.items()}
    if config is not None:
        cfg_obj = None
    cfg = config_from(cfg_obj, config, num_classes)
    net = Yolact(cfg)
    net.load_state_dict_checked(sd)
    return net.eval()


# ----------------------------------------------------------------------------- OpenCV check

class CvDeformConv2d:
    """OpenCV DNN custom layer (numpy) for objrecon.DeformConv2d, to validate exports."""

    def __init__(self, params, blobs):
        self.stride = int(params.get("stride", 1))
        self.padding = int(params.get("padding", 1))
        self.dilation = int(params.get("dilation", 1))
        self.weight = blobs[0]
        self.bias = blobs[1].reshape(-1) if len(blobs) > 1 else None

    def getMemoryShapes(self, inputs):
        x, om = inputs[0], inputs[1]
        return [[x[0], int(self.weight.shape[0]), om[2], om[3]]]

    def forward(self, inputs):
        return [deform_conv2d_np(inputs[0], inputs[1], self.weight, self.bias, self.stride,
                                 self.padding, self.dilation)]


_CV2_REGISTERED: list = []


def cv2_layer_type() -> str:
    """OpenCV (>= 4.6) prefixes custom ONNX node types with their domain."""
    return f"{CUSTOM_DOMAIN}.DeformConv2d"


def cv2_run(onnx_bytes: bytes, inputs: Dict[str, np.ndarray], outputs):
    """Load a graph with cv2.dnn (numpy DCN registered) and run it; returns the outputs."""
    import cv2
    if not _CV2_REGISTERED:
        # registering twice aborts the process (uncatchable C++ exception): once per process
        cv2.dnn_registerLayer(cv2_layer_type(), CvDeformConv2d)
        _CV2_REGISTERED.append(True)
    with tempfile.NamedTemporaryFile(suffix=".onnx") as f:
        f.write(onnx_bytes)
        f.flush()
        net = cv2.dnn.readNetFromONNX(f.name)
    net.setPreferableBackend(cv2.dnn.DNN_BACKEND_OPENCV)
    for k, v in inputs.items():
        net.setInput(np.ascontiguousarray(v, dtype=np.float32), k)
    return net.forward(list(outputs))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--checkpoint", help="training checkpoint (dict with 'model' and 'config')")
    src.add_argument("--state-dict", help="bare state dict (needs --config)")
    ap.add_argument("--config", default=None, help="config name (overrides the checkpoint's)")
    ap.add_argument("--num-classes", type=int, default=None)
    ap.add_argument("--out", required=True)
    ap.add_argument("--provenance", default=None, help="JSON object merged into provenance")
    ap.add_argument("--check-cv2", action="store_true",
                    help="load the exported graphs with cv2.dnn and compare with PyTorch")
    a = ap.parse_args(argv)
    torch.set_num_threads(2)
    path = a.checkpoint or a.state_dict
    if a.state_dict and not a.config:
        ap.error("--state-dict needs --config")
    try:
        net = load_checkpoint(path, a.config, a.num_classes)
    except (OSError, ValueError, KeyError, RuntimeError, EOFError) as e:
        print(f"error: {path}: {e}", file=sys.stderr)
        return 1
    prov = {"source": os.path.basename(path)}
    obj = torch.load(path, map_location="cpu") if a.checkpoint else None
    if isinstance(obj, dict):
        for k in ("iteration", "epoch", "provenance", "train_info"):
            if k in obj and isinstance(obj[k], (int, float, str, dict, list)):
                prov[k] = obj[k]
    if a.provenance:
        prov.update(json.loads(a.provenance))
    mf = export_model(net, a.out, prov)
    print(f"wrote {a.out}: {net.cfg.name}, {net.cfg.num_classes} classes, "
          f"{net.cfg.input_size}x{net.cfg.input_size}, main graph {len(mf.main_onnx) / 1e6:.2f} MB")
    if a.check_cv2:
        err = compare_cv2(net, mf)
        print("cv2.dnn vs PyTorch max abs diff:", {k: float(f"{v:.3g}") for k, v in err.items()})
    return 0


def compare_cv2(net: Yolact, mf: modelfile.ModelFile, seed: int = 0) -> Dict[str, float]:
    s = net.cfg.input_size
    g = torch.Generator().manual_seed(seed)
    x = torch.randn(1, 3, s, s, generator=g)
    net.eval()
    with torch.no_grad():
        o = net(x)
    outs = cv2_run(mf.main_onnx, {"input": x.numpy()}, ["loc", "conf", "mask", "proto"])
    err = {k: float(np.abs(v - o[k].numpy()).max()) for k, v in zip(["loc", "conf", "mask", "proto"], outs)}
    hp, wp = proto_size(s, s)
    m = torch.rand(3, 1, hp, wp, generator=g)
    with torch.no_grad():
        ref = net.maskiou_net(m).numpy()
    (mi,) = cv2_run(mf.maskiou_onnx, {"masks": m.numpy()}, ["maskiou"])
    err["maskiou"] = float(np.abs(mi - ref).max())
    return err


if __name__ == "__main__":
    sys.exit(main())
