"""Official checkpoints: our state dict equals the official layout (key list derived from the
official source, dbolya/yolact yolact.py / backbone.py / data/config.py), and a randomly
initialised checkpoint in that layout converts into a .yolact that loads in OpenCV's DNN and
gives the PyTorch model's outputs."""
from collections import OrderedDict

import numpy as np
import pytest
import torch

from objrecon_yolact import convert_official, export, modelfile
from objrecon_yolact.config import COCO_CLASSES, get_config
from objrecon_yolact.model import Yolact

torch.set_num_threads(2)


def official_layout(layers, dcn_layers, dcn_interval, num_classes, fpn=256, mask_dim=32):
    """name -> shape of the official Yolact state dict (yolact_plus configs), written from the
    official code: ResNetBackbone._make_layer (Bottleneck, DCN with conv_offset_mask), FPN with
    lat/pred/downsample layers, make_net protonet [(256,3)]*3 + up + (256,3) + (32,1),
    PredictionModule with extra_head_net [(256,3)] shared by all heads, semantic_seg_conv,
    FastMaskIoUNet [(8,3,s2),(16..),(32..),(64..),(128..)] + (num_classes-1, 1)."""
    sd = OrderedDict()

    def conv(name, cout, cin, k, bias):
        sd[name + ".weight"] = (cout, cin, k, k)
        if bias:
            sd[name + ".bias"] = (cout,)

    def bn(name, c):
        for p in ("weight", "bias", "running_mean", "running_var"):
            sd[f"{name}.{p}"] = (c,)
        sd[f"{name}.num_batches_tracked"] = ()

    conv("backbone.conv1", 64, 3, 7, False)
    bn("backbone.bn1", 64)
    inplanes = 64
    for s, (n, nd) in enumerate(zip(layers, dcn_layers)):
        planes = 64 * 2 ** s
        for b in range(n):
            use = (nd >= n) if b == 0 else ((b + nd) >= n and b % dcn_interval == 0)
            p = f"backbone.layers.{s}.{b}"
            conv(p + ".conv1", planes, inplanes, 1, False)
            bn(p + ".bn1", planes)
            if use:
                sd[p + ".conv2.weight"] = (planes, planes, 3, 3)
                sd[p + ".conv2.bias"] = (planes,)
                conv(p + ".conv2.conv_offset_mask", 27, planes, 3, True)
            else:
                conv(p + ".conv2", planes, planes, 3, False)
            bn(p + ".bn2", planes)
            conv(p + ".conv3", planes * 4, planes, 1, False)
            bn(p + ".bn3", planes * 4)
            if b == 0:
                conv(p + ".downsample.0", planes * 4, inplanes, 1, False)
                bn(p + ".downsample.1", planes * 4)
            inplanes = planes * 4
    for i, c in enumerate(reversed([512, 1024, 2048])):
        conv(f"fpn.lat_layers.{i}", fpn, c, 1, True)
    for i in range(3):
        conv(f"fpn.pred_layers.{i}", fpn, fpn, 3, True)
    for i in range(2):
        conv(f"fpn.downsample_layers.{i}", fpn, fpn, 3, True)
    for i in (0, 2, 4, 8):
        conv(f"proto_net.{i}", 256, 256 if i else fpn, 3, True)
    conv("proto_net.10", mask_dim, 256, 1, True)
    conv("prediction_layers.0.upfeature.0", 256, fpn, 3, True)
    conv("prediction_layers.0.bbox_layer", 9 * 4, 256, 3, True)
    conv("prediction_layers.0.conf_layer", 9 * num_classes, 256, 3, True)
    conv("prediction_layers.0.mask_layer", 9 * mask_dim, 256, 3, True)
    conv("semantic_seg_conv", num_classes - 1, fpn, 1, True)
    cin = 1
    for i, c in enumerate((8, 16, 32, 64, 128)):
        conv(f"maskiou_net.maskiou_net.{2 * i}", c, cin, 3, True)
        cin = c
    conv("maskiou_net.maskiou_net.10", num_classes - 1, 128, 1, True)
    return sd


def shapes(sd):
    return {k: tuple(v.shape) for k, v in sd.items()}


@pytest.mark.parametrize("name,layers,dcn,interval", [
    ("yolact_plus_resnet50", (3, 4, 6, 3), (0, 4, 6, 3), 1),      # resnet50_dcnv2_backbone
    ("yolact_plus_resnet101", (3, 4, 23, 3), (0, 4, 23, 3), 3),   # resnet101_dcn_inter3_backbone
])
def test_state_dict_equals_official_layout(name, layers, dcn, interval):
    net = Yolact(get_config(name, num_classes=81))
    ours = shapes(net.state_dict())
    official = official_layout(layers, dcn, interval, 81)
    assert set(ours) - set(official) == set()
    assert set(official) - set(ours) == set()
    assert {k: v for k, v in ours.items() if official[k] != v} == {}
    ndcn = sum(k.endswith("conv_offset_mask.weight") for k in ours)
    assert ndcn == (13 if name.endswith("50") else 11)


@pytest.fixture(scope="module")
def official_checkpoint(tmp_path_factory):
    """A randomly initialised R-50 COCO checkpoint in the official layout (saved like
    Yolact.save_weights: torch.save(state_dict)), with non-zero DCN offsets and random BN."""
    torch.manual_seed(0)
    net = Yolact(get_config("yolact_plus_resnet50", num_classes=81))
    g = torch.Generator().manual_seed(5)
    with torch.no_grad():
        for name, m in net.named_modules():
            if hasattr(m, "conv_offset_mask"):
                m.conv_offset_mask.weight.normal_(0, 0.02, generator=g)
                m.conv_offset_mask.bias.normal_(0, 1.5, generator=g)
                m.bias.normal_(0, 0.1, generator=g)
            if isinstance(m, torch.nn.BatchNorm2d):
                m.weight.uniform_(0.3, 1.0, generator=g)
                m.bias.normal_(0, 0.1, generator=g)
                m.running_mean.normal_(0, 0.1, generator=g)
                m.running_var.uniform_(0.5, 2.0, generator=g)
    sd = net.state_dict()
    assert shapes(sd) == official_layout((3, 4, 6, 3), (0, 4, 6, 3), 1, 81)
    path = tmp_path_factory.mktemp("off") / "yolact_plus_resnet50_0_0.pth"
    torch.save(sd, path)
    return net.eval(), path


def test_infer_config_from_official_weights(official_checkpoint):
    _, path = official_checkpoint
    sd = convert_official.clean_state_dict(torch.load(path))
    cfg = convert_official.infer_config(sd, 550)
    assert cfg.layers == (3, 4, 6, 3) and cfg.block == "bottleneck" and cfg.num_classes == 81
    assert len(cfg.dcn_explicit) == 13 and cfg.fpn_features == 256 and cfg.mask_dim == 32
    assert cfg.class_names == COCO_CLASSES and cfg.class_ids == tuple(range(1, 81))
    assert cfg.name == "yolact_plus_resnet50"
    with pytest.raises(convert_official.ConversionError):
        convert_official.infer_config({k: v for k, v in sd.items()
                                       if not k.startswith("maskiou_net")})


def test_convert_and_run_in_opencv(official_checkpoint, tmp_path):
    net, path = official_checkpoint
    out = tmp_path / "coco.yolact"
    # 256x256 keeps the test fast (the network is fully convolutional; 550 is the default)
    assert convert_official.main(["--weights", str(path), "--out", str(out),
                                  "--input-size", "256"]) == 0
    mf = modelfile.load(str(out))
    meta = mf.meta
    assert meta["num_classes"] == 81 and meta["class_names"][0] == "person"
    assert meta["class_ids"] == list(range(1, 81)) and meta["channel_order"] == "BGR"
    assert meta["input_width"] == 256 and meta["priors"]["num_priors"] == 12276
    # the official net takes RGB planes: converted(x_bgr) == official(x_bgr[:, ::-1])
    x = torch.randn(1, 3, 256, 256, generator=torch.Generator().manual_seed(2))
    with torch.no_grad():
        ref = net(x[:, [2, 1, 0]])
    outs = export.cv2_run(mf.main_onnx, {"input": x.numpy()}, ["loc", "conf", "mask", "proto"])
    for k, v in zip(["loc", "conf", "mask", "proto"], outs):
        scale = max(1.0, float(ref[k].abs().max()))
        np.testing.assert_allclose(v, ref[k].numpy(), atol=2e-4 * scale, err_msg=k)
    m = torch.rand(2, 1, 64, 64, generator=torch.Generator().manual_seed(3))
    (mi,) = export.cv2_run(mf.maskiou_onnx, {"masks": m.numpy()}, ["maskiou"])
    with torch.no_grad():
        np.testing.assert_allclose(mi, net.maskiou_net(m).numpy(), atol=1e-5)


def test_bad_weights_give_one_error_line(tmp_path, capsys):
    bad = tmp_path / "bad.pth"
    torch.save({"foo": torch.zeros(1)}, bad)
    assert convert_official.main(["--weights", str(bad), "--out", str(tmp_path / "x.yolact")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ")
