"""The three source formats from Python: a plain folder and a TUM sequence built (as links) from
shared frames give the same pixels as the files, and the same points as the YCB-Video frame."""

import json
import os

import cv2
import numpy as np

import objrecon
from conftest import DATA, require, same_points


def test_folder_source_equals_ycbv_frame(scene, tmp_path):
    src = scene("0001")
    frame = src[0]
    (tmp_path / "color").mkdir()
    (tmp_path / "depth").mkdir()
    os.symlink(frame.source, tmp_path / "color" / "a.png")
    os.symlink(frame.source.replace("-color.png", "-depth.png"), tmp_path / "depth" / "a.png")
    K = frame.intrinsics
    (tmp_path / "intrinsics.json").write_text(json.dumps(
        {"width": 640, "height": 480, "intrinsic_matrix": [K.fx, 0, 0, K.skew, K.fy, 0, K.cx, K.cy, 1]}))
    folder = objrecon.open_source(str(tmp_path), format="folder", depth_scale=10000.0)
    assert len(folder) == 1 and "folder" in folder.description.lower()
    f = folder[0]
    assert f.id == "a" and f.gt_label is None
    np.testing.assert_array_equal(f.color, frame.color)
    np.testing.assert_array_equal(f.depth, frame.depth)
    same_points(objrecon.reconstruct(f, threads=1).points, objrecon.reconstruct(frame, threads=1).points)


def test_tum_source(tmp_path):
    color = require(DATA / "single-frames" / "TUM_color.png")
    depth = require(DATA / "single-frames" / "TUM_depth.png")
    os.symlink(color, tmp_path / "c.png")
    os.symlink(depth, tmp_path / "d.png")
    (tmp_path / "rgb.txt").write_text("# timestamp filename\n1305031102.175304 c.png\n")
    (tmp_path / "depth.txt").write_text("1305031102.160407 d.png\n")
    tum = objrecon.open_source(str(tmp_path), tum_intrinsics="fr1")
    frames = list(tum)
    assert len(frames) == len(tum) == 1
    f = frames[0]
    assert f.id == "1305031102.175304"
    assert (f.intrinsics.fx, f.intrinsics.cy) == (517.3, 255.3)  # TUM fr1
    png = cv2.imread(str(depth), cv2.IMREAD_UNCHANGED)
    np.testing.assert_array_equal(f.depth, png.astype(np.float32) * np.float32(1 / 5000))
    np.testing.assert_array_equal(f.color, cv2.cvtColor(cv2.imread(str(color)), cv2.COLOR_BGR2RGB))
    r = objrecon.reconstruct(f, threads=1)
    assert len(r.objects) >= 1 and np.all(r.points["xyz"][:, 2] > 0)
