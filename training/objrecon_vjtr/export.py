"""Exports a trained learned-VJTR checkpoint to a `.vjtr` file for `--depth learned`.

  python3 -m objrecon_vjtr.export --ckpt DIR/ckpt.pt --out models/vjtr-....vjtr [--min-confidence 0.5]

The graph is ONNX opset 11 with a dynamic batch axis; Identity nodes on initializers are folded
away (OpenCV 4.6 DNN cannot load them) with the YOLACT exporter's fold_identities."""
import argparse
import io
import json
import os

import onnx
import torch

from objrecon_yolact.export import fold_identities

from . import crops, modelfile
from .model import NetConfig, VjtrNet, param_count

OPSET = 11


def load_net(ckpt_path):
    ck = torch.load(ckpt_path)
    net = VjtrNet(NetConfig(**ck["cfg"]))
    net.load_state_dict(ck["model"])
    return net.eval(), ck


def onnx_bytes(net):
    cfg = net.cfg
    x = torch.zeros(2, cfg.in_channels, cfg.size, cfg.size)
    buf = io.BytesIO()
    with torch.no_grad():
        torch.onnx.export(net, (x,), buf, opset_version=OPSET, input_names=["input"], output_names=["output"],
                          dynamic_axes={"input": {0: "batch"}, "output": {0: "batch"}}, do_constant_folding=True,
                          training=torch.onnx.TrainingMode.EVAL)
    m = onnx.load_from_string(buf.getvalue())
    fold_identities(m)
    onnx.checker.check_model(m)
    return m.SerializeToString()


def metadata(net, combo, min_confidence, provenance=None):
    cfg = net.cfg
    return {"format": "objrecon-vjtr", "combo": combo, "channels": list(crops.COMBOS[combo]), "size": cfg.size,
            "scale_m": float(crops.SCALE), "clip": float(crops.CLIP), "stride": crops.STRIDE,
            "lattice_a": crops.LATTICE_A, "min_confidence": min_confidence, "net": cfg.to_dict(),
            "params": param_count(net), "provenance": provenance or {}}


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--ckpt", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--min-confidence", type=float, default=0.5)
    a = ap.parse_args(argv)
    net, ck = load_net(a.ckpt)
    prov = {"iterations": ck["iter"], "train_seconds": round(ck["seconds"], 1)}
    val = os.path.join(os.path.dirname(a.ckpt), "val.json")
    if os.path.exists(val):
        prov["val"] = json.load(open(val)).get("val")
    modelfile.write(a.out, metadata(net, ck["combo"], a.min_confidence, prov), onnx_bytes(net))
    print(f"wrote {a.out} ({os.path.getsize(a.out)} bytes)")


if __name__ == "__main__":
    main()
