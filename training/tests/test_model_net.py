"""The network: official state-dict names, forward outputs in train / eval mode, init."""
import pytest
import torch

from objrecon_yolact.config import YolactConfig, get_config
from objrecon_yolact.model import Yolact, build_model, count_macs, count_params

torch.set_num_threads(2)


@pytest.fixture(scope="module")
def small():
    torch.manual_seed(0)
    return build_model("yolact_plus_resnet18_light", input_size=256, width=0.25, fpn_features=32)


def test_train_mode_outputs(small):
    small.train()
    x = torch.randn(2, 3, 256, 256)
    o = small(x)
    n = 12276
    assert set(o) == {"loc", "conf", "mask", "priors", "proto", "segm"}
    assert o["loc"].shape == (2, n, 4)
    assert o["conf"].shape == (2, n, 22)
    assert o["mask"].shape == (2, n, 32)
    assert o["priors"].shape == (n, 4)
    assert o["proto"].shape == (2, 64, 64, 32)
    assert o["segm"].shape == (2, 21, 32, 32)
    assert float(o["mask"].abs().max()) <= 1.0 and float(o["proto"].min()) >= 0.0
    # logits in train mode: not normalised
    assert not torch.allclose(o["conf"].sum(-1), torch.ones(2, n))
    (o["loc"].sum() + o["conf"].sum() + o["mask"].sum() + o["segm"].sum()).backward()
    assert small.backbone.layers[1][0].conv1.conv_offset_mask.weight.grad is not None


def test_eval_mode_softmax_and_background_init(small):
    small.eval()
    with torch.no_grad():
        o = small(torch.randn(1, 3, 256, 256))
    assert "segm" not in o
    torch.testing.assert_close(o["conf"].sum(-1), torch.ones(1, 12276))
    # conf bias initialised for a background probability of 0.99
    assert float(o["conf"][0, :, 0].mean()) > 0.9


def test_maskiou_net_shape(small):
    with torch.no_grad():
        y = small.maskiou_net(torch.rand(5, 1, 64, 64))
    assert y.shape == (5, 21) and float(y.min()) >= 0


def test_official_names_present():
    net = Yolact(get_config("yolact_plus_resnet18_light"))
    keys = set(net.state_dict())
    for k in ["backbone.conv1.weight", "backbone.bn1.running_var",
              "backbone.layers.0.0.conv1.weight", "backbone.layers.1.0.downsample.0.weight",
              "backbone.layers.1.0.conv1.conv_offset_mask.weight", "backbone.layers.1.0.conv1.bias",
              "fpn.lat_layers.0.weight", "fpn.pred_layers.2.bias", "fpn.downsample_layers.1.weight",
              "proto_net.0.weight", "proto_net.8.weight", "proto_net.10.weight",
              "prediction_layers.0.upfeature.0.weight", "prediction_layers.0.bbox_layer.weight",
              "prediction_layers.0.conf_layer.weight", "prediction_layers.0.mask_layer.weight",
              "semantic_seg_conv.weight", "maskiou_net.maskiou_net.0.weight",
              "maskiou_net.maskiou_net.10.weight"]:
        assert k in keys, k
    assert not any(k.startswith("prediction_layers.1") for k in keys)


def test_light_budget():
    net = Yolact(get_config("yolact_plus_resnet18_light"))
    m = count_macs(net)
    assert m["total"] < 1.7e9             # 1.64 GMACs at 320x320
    assert count_params(net) < 4.0e6


def test_config_roundtrip_and_overrides():
    cfg = get_config("yolact_plus_resnet50", num_classes=81)
    assert cfg.class_names[0] == "person" and len(cfg.class_ids) == 80
    again = YolactConfig.from_dict(cfg.to_dict())
    assert again == cfg
    c2 = cfg.copy(input_size=300)
    assert c2.pred_scales[0][0] == pytest.approx(24 * 300 / 550)
    with pytest.raises(ValueError):
        get_config("yolact_plus_resnet18_light", class_names=("a", "b"))
