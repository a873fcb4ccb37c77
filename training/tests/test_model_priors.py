"""Priors: order and values against hand-computed cases (docs/yolact.md, official make_priors)."""
import math

import numpy as np
import pytest
import torch

from objrecon_yolact.config import get_config, official_scales
from objrecon_yolact.model import build_model
from objrecon_yolact.priors import (level_sizes, make_priors_np, priors_for_config,
                                    priors_metadata, proto_size)

torch.set_num_threads(2)


def test_level_sizes_official_and_light():
    assert level_sizes(550, 550) == [(69, 69), (35, 35), (18, 18), (9, 9), (5, 5)]
    assert level_sizes(320, 320) == [(40, 40), (20, 20), (10, 10), (5, 5), (3, 3)]
    assert level_sizes(256, 256) == [(32, 32), (16, 16), (8, 8), (4, 4), (2, 2)]
    assert proto_size(550, 550) == (138, 138)
    assert proto_size(320, 320) == (80, 80)


def test_hand_computed_order_and_values():
    # one level of 1 row x 2 columns, scales 10 and 20, ratios 1, 1/2, 2, max_size 100
    p = make_priors_np([(1, 2)], [[10.0, 20.0]], [1.0, 0.5, 2.0], 100)
    r = math.sqrt(0.5)
    s2 = math.sqrt(2.0)
    expect = []
    for x in (0.25, 0.75):                        # columns i (row j = 0, y = 0.5)
        for sc in (10.0, 20.0):                   # scale-major ...
            for ar in (1.0, 0.5, 2.0):            # ... then aspect ratio
                q = math.sqrt(ar)
                expect.append((x, 0.5, sc * q / 100, sc / q / 100))
    np.testing.assert_allclose(p, np.array(expect, np.float32), rtol=0, atol=1e-7)
    assert p.shape == (12, 4)
    # spot values written out by hand
    np.testing.assert_allclose(p[1], [0.25, 0.5, 0.1 * r, 0.1 / r], atol=1e-7)
    np.testing.assert_allclose(p[5], [0.25, 0.5, 0.2 * s2, 0.2 / s2], atol=1e-7)
    np.testing.assert_allclose(p[6], [0.75, 0.5, 0.1, 0.1], atol=1e-7)


def test_rows_before_columns_and_levels_in_order():
    p = make_priors_np([(2, 3), (1, 1)], [[5.0], [7.0]], [1.0], 10)
    # level 0: (j, i) = (0,0) (0,1) (0,2) (1,0) ...
    np.testing.assert_allclose(p[:6, 0], [1 / 6, 3 / 6, 5 / 6] * 2, atol=1e-7)
    np.testing.assert_allclose(p[:6, 1], [0.25] * 3 + [0.75] * 3, atol=1e-7)
    np.testing.assert_allclose(p[6], [0.5, 0.5, 0.7, 0.7], atol=1e-7)


def test_official_550_priors():
    cfg = get_config("yolact_plus_resnet101")
    p = priors_for_config(cfg).numpy()
    assert p.shape == ((69 * 69 + 35 * 35 + 18 * 18 + 9 * 9 + 5 * 5) * 9, 4) == (57744, 4)
    # first location of P3: scales 24, 24*2^(1/3), 24*2^(2/3); ratios 1, 1/2, 2
    c = 0.5 / 69
    sc = [24 * 2 ** (j / 3) for j in range(3)]
    exp = [[c, c, s * math.sqrt(a) / 550, s / math.sqrt(a) / 550] for s in sc for a in (1, .5, 2)]
    np.testing.assert_allclose(p[:9], np.array(exp, np.float32), atol=1e-7)
    # last prior: P7 (4, 4), scale 384*2^(2/3), ratio 2
    s, a = 384 * 2 ** (2 / 3), 2.0
    np.testing.assert_allclose(p[-1], [4.5 / 5, 4.5 / 5, s * math.sqrt(a) / 550,
                                       s / math.sqrt(a) / 550], atol=1e-6)
    assert official_scales(550)[1][1] == pytest.approx(48 * 2 ** (1 / 3))


def test_scaled_inputs_keep_relative_sizes():
    a = priors_for_config(get_config("yolact_plus_resnet18_light", input_size=550)).numpy()
    cfg = get_config("yolact_plus_resnet18_light")
    b = priors_for_config(cfg).numpy()
    assert b.shape == (19206, 4)
    # same relative anchor sizes per level at any input size
    np.testing.assert_allclose(a[:9, 2:], b[:9, 2:], rtol=1e-6)
    md = priors_metadata(cfg)
    assert md["num_priors"] == 19206 and md["max_size"] == 320
    assert md["conv_sizes"] == [[40, 40], [20, 20], [10, 10], [5, 5], [3, 3]]
    again = make_priors_np([tuple(c) for c in md["conv_sizes"]], md["scales"],
                           md["aspect_ratios"], md["max_size"])
    np.testing.assert_array_equal(again, b)


def test_network_outputs_match_priors_count():
    net = build_model("yolact_plus_resnet18_light", input_size=256).eval()
    with torch.no_grad():
        o = net(torch.zeros(1, 3, 256, 256))
    n = (32 * 32 + 16 * 16 + 8 * 8 + 4 * 4 + 2 * 2) * 9
    assert o["loc"].shape == (1, n, 4) and o["priors"].shape == (n, 4)
