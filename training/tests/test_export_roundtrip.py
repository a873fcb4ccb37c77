"""Export: the .yolact container, the ONNX graphs (checker, custom DCN node, no Identity),
loading in OpenCV's DNN (numpy DCN custom layer) with the same outputs as PyTorch, the CLI."""
import json
import struct

import numpy as np
import onnx
import pytest
import torch
from onnx import TensorProto, helper

from objrecon_yolact import export, modelfile
from objrecon_yolact.model import build_model

torch.set_num_threads(2)


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    torch.manual_seed(0)
    net = build_model("yolact_plus_resnet18_light", input_size=256, width=0.25, fpn_features=32)
    g = torch.Generator().manual_seed(3)
    for m in net.modules():                     # non-zero offsets so that the DCN matters
        if hasattr(m, "conv_offset_mask"):
            with torch.no_grad():
                m.conv_offset_mask.weight.normal_(0, 0.05, generator=g)
                m.conv_offset_mask.bias.normal_(0, 2.0, generator=g)
        if isinstance(m, torch.nn.BatchNorm2d):
            with torch.no_grad():
                m.weight.uniform_(0.5, 1.5, generator=g)
                m.running_mean.normal_(0, 0.1, generator=g)
    net.eval()
    path = tmp_path_factory.mktemp("exp") / "m.yolact"
    mf = export.export_model(net, str(path), {"test": True})
    return net, path, mf


def test_container_roundtrip(exported):
    net, path, mf = exported
    back = modelfile.load(str(path))
    assert back.meta == json.loads(json.dumps(mf.meta))
    assert back.main_onnx == mf.main_onnx and back.maskiou_onnx == mf.maskiou_onnx
    meta = back.meta
    assert meta["format"] == "objrecon-yolact" and meta["version"] == 1
    assert meta["num_classes"] == 22 and len(meta["class_names"]) == 21
    assert meta["class_ids"] == list(range(1, 22)) and meta["class_names"][0] == "002_master_chef_can"
    assert meta["input_width"] == meta["input_height"] == 256
    assert meta["priors"]["num_priors"] == 12276
    assert meta["proto_height"] == meta["proto_width"] == 64
    assert meta["nms"] == {"conf_thresh": 0.05, "nms_thresh": 0.5, "top_k": 200,
                           "max_num_detections": 100}
    assert meta["variances"] == [0.1, 0.2] and meta["rescore_mask"] is True
    assert meta["provenance"]["test"] is True
    raw = path.read_bytes()
    assert raw[:8] == b"ORYOLACT" and struct.unpack_from("<I", raw, 8)[0] == 1


def test_corrupt_files_are_rejected(exported):
    _, path, _ = exported
    raw = path.read_bytes()
    bad = [b"", raw[:10], b"XXYOLACT" + raw[8:], raw[:-1], raw + b"\0",
           raw[:12] + struct.pack("<I", 0) + raw[16:]]
    j = struct.unpack_from("<I", raw, 12)[0]
    bad.append(raw[:16] + b"{" * j + raw[16 + j:])           # bad JSON
    for b in bad:
        with pytest.raises(modelfile.ModelFileError):
            modelfile.loads(b)
    meta = json.loads(raw[16:16 + j])
    meta["class_names"] = meta["class_names"][:-1]
    with pytest.raises(modelfile.ModelFileError):
        modelfile.loads(modelfile.dumps(modelfile.ModelFile(meta, b"x")))


def test_onnx_graphs(exported):
    _, _, mf = exported
    m = onnx.load_from_string(mf.main_onnx)
    onnx.checker.check_model(m)
    ops = [n.op_type for n in m.graph.node]
    assert "Identity" not in ops
    assert "BatchNormalization" not in ops          # BN after a DCN is folded into it too
    dcn = [n for n in m.graph.node if n.op_type == "DeformConv2d"]
    assert len(dcn) == 6 and all(n.domain == "objrecon" for n in dcn)
    inits = {t.name for t in m.graph.initializer}
    for n in dcn:
        assert len(n.input) == 4 and n.input[2] in inits and n.input[3] in inits
        assert {a.name: a.i for a in n.attribute}.keys() == {"stride", "padding", "dilation"}
    strides = sorted(next(a.i for a in n.attribute if a.name == "stride") for n in dcn)
    assert strides == [1, 1, 1, 2, 2, 2]
    assert {(o.domain, o.version) for o in m.opset_import} == {("", 11), ("objrecon", 1)}
    assert [i.name for i in m.graph.input] == ["input"]
    outs = {o.name: [d.dim_value for d in o.type.tensor_type.shape.dim] for o in m.graph.output}
    assert outs == {"loc": [1, 12276, 4], "conf": [1, 12276, 22], "mask": [1, 12276, 32],
                    "proto": [1, 64, 64, 32]}
    mi = onnx.load_from_string(mf.maskiou_onnx)
    onnx.checker.check_model(mi)
    assert [i.name for i in mi.graph.input] == ["masks"] and mi.graph.output[0].name == "maskiou"
    d = mi.graph.output[0].type.tensor_type.shape.dim
    assert d[0].dim_param == "M" and d[1].dim_value == 21
    # shapes propagate through the custom node: value_info of a DCN output is complete
    vi = {v.name: [x.dim_value for x in v.type.tensor_type.shape.dim] for v in m.graph.value_info}
    assert vi[dcn[0].output[0]] == [1, 32, 32, 32]


def test_opencv_loads_and_matches_pytorch(exported):
    net, _, mf = exported
    err = export.compare_cv2(net, mf)
    assert max(err.values()) < 1e-4, err


def test_fold_identities_on_initializer():
    w = helper.make_tensor("w", TensorProto.FLOAT, [1], [2.0])
    g = helper.make_graph(
        [helper.make_node("Identity", ["w"], ["w2"]), helper.make_node("Mul", ["x", "w2"], ["y"]),
         helper.make_node("Identity", ["w"], ["z"])], "g",
        [helper.make_tensor_value_info("x", TensorProto.FLOAT, [1])],
        [helper.make_tensor_value_info("y", TensorProto.FLOAT, [1]),
         helper.make_tensor_value_info("z", TensorProto.FLOAT, [1])], [w])
    m = helper.make_model(g, opset_imports=[helper.make_opsetid("", 11)])
    assert export.fold_identities(m) == 2
    onnx.checker.check_model(m)
    # each Identity on an initializer becomes its own copy (no shared initializers)
    assert [n.op_type for n in m.graph.node] == ["Mul"] and list(m.graph.node[0].input) == ["x", "w2"]
    assert {t.name for t in m.graph.initializer} == {"w2", "z"}


def test_cli_from_checkpoint_and_state_dict(tmp_path):
    torch.manual_seed(1)
    net = build_model("yolact_plus_resnet18_light", input_size=256, width=0.25, fpn_features=32)
    ck = tmp_path / "ck.pt"
    torch.save({"model": net.state_dict(), "config": net.cfg.to_dict(), "iteration": 7}, ck)
    out = tmp_path / "a.yolact"
    assert export.main(["--checkpoint", str(ck), "--out", str(out)]) == 0
    meta = modelfile.load(str(out)).meta
    assert meta["provenance"]["iteration"] == 7 and meta["input_width"] == 256
    sd = tmp_path / "sd.pth"
    torch.save(net.state_dict(), sd)
    # the default light config has other shapes: one error line, exit code 1
    assert export.main(["--state-dict", str(sd), "--config", "yolact_plus_resnet18_light",
                        "--out", str(tmp_path / "b.yolact")]) == 1
    assert not (tmp_path / "b.yolact").exists()
    net2 = build_model("yolact_plus_resnet18_light")
    torch.save(net2.state_dict(), sd)
    assert export.main(["--state-dict", str(sd), "--config", "yolact_plus_resnet18_light",
                        "--out", str(tmp_path / "b.yolact")]) == 0
    assert modelfile.load(str(tmp_path / "b.yolact")).meta["input_width"] == 320
