"""Oracle: the Python API gives exactly what `objrecon run` / `objrecon eval` write for the same frames."""

import json

import cv2
import numpy as np
import pytest

import objrecon
from conftest import SHIPPED_MODEL, read_ply, require, same_points


def check_frame(out, frame, r):
    """r (a Reconstruction of frame) against the CLI's FID.ply, FID-instances.png and FID.json."""
    same_points(r.points, read_ply(out / f"{frame.id}.ply"))
    png = cv2.imread(str(out / f"{frame.id}-instances.png"), cv2.IMREAD_UNCHANGED)
    np.testing.assert_array_equal(r.instances, png)
    meta = json.loads((out / f"{frame.id}.json").read_text())["instances"]
    assert [(m["id"], m["class_id"], m["class_name"], m["kept"], m["dropped"]) for m in meta] == [
        (o.id, o.class_id, o.class_name, len(o.points), len(o.dropped)) for o in r.objects
    ]
    assert len(r.points) > 1000


def test_geometric_equals_cli(scene, cli, tmp_path):
    src = scene("0001")
    cli("run", "--input", src.description.split()[2], "--out", tmp_path, "--max-frames", 2, "--threads", 1)
    for i in range(2):
        frame = src[i]
        check_frame(tmp_path, frame, objrecon.reconstruct(frame, threads=1))


def test_geometric_two_threads_equals_cli(scene, cli, tmp_path):
    src = scene("0000")
    cli("run", "--input", src.description.split()[2], "--out", tmp_path, "--max-frames", 1, "--threads", 2)
    frame = src[0]
    check_frame(tmp_path, frame, objrecon.reconstruct(frame, threads=2))


def test_ground_truth_paper_bcc_equals_cli(scene, cli, tmp_path):
    src = scene("0002")
    cli("run", "--input", src.description.split()[2], "--out", tmp_path, "--max-frames", 1, "--threads", 1,
        "--segmenter", "ground-truth", "--bcc", "paper", "--depth", "recover")
    frame = src[0]
    r = objrecon.reconstruct(frame, segmenter="ground-truth", segmenter_params={"class_names": src.class_names},
                             bcc={"mode": "paper"}, vjtr=objrecon.VjtrParams(depth="recover"))
    check_frame(tmp_path, frame, r)
    assert r.objects[0].class_name == "006_mustard_bottle"


def test_arrays_equal_frame_and_cli(scene, cli, tmp_path):
    """color/depth/K as plain arrays (depth as the file's uint16 / factor_depth) give the CLI's output too."""
    src = scene("0001")
    cli("run", "--input", src.description.split()[2], "--out", tmp_path, "--max-frames", 1, "--threads", 1)
    frame = src[0]
    color = cv2.cvtColor(cv2.imread(frame.source), cv2.COLOR_BGR2RGB)
    depth = cv2.imread(frame.source.replace("-color.png", "-depth.png"), cv2.IMREAD_UNCHANGED)
    assert depth.dtype == np.uint16
    r = objrecon.reconstruct(color, depth, frame.K, depth_scale=10000.0, threads=1)
    check_frame(tmp_path, frame, r)


def test_yolact_equals_cli(scene, cli, tmp_path):
    require(SHIPPED_MODEL)
    src = scene("0000")
    cli("run", "--input", src.description.split()[2], "--out", tmp_path, "--max-frames", 1, "--threads", 1,
        "--segmenter", "yolact", "--model", SHIPPED_MODEL)
    frame = src[0]
    seg = objrecon.YolactSegmenter(model=SHIPPED_MODEL, threads=1, expected_classes=len(src.class_names) - 1)
    r = objrecon.reconstruct(frame, segmenter=seg, threads=1)
    check_frame(tmp_path, frame, r)
    assert {o.class_name for o in r.objects} >= {"009_gelatin_box", "025_mug"}


def test_run_and_evaluate_equal_cli(scene, cli, tmp_path):
    src = scene("0001")
    py_out, cli_out = tmp_path / "py", tmp_path / "cli"
    summary = objrecon.run(src, py_out, segmenter="ground-truth", max_frames=2, threads=1)
    assert summary.frames == 2 and summary.points > 0
    cli("run", "--input", src.description.split()[2], "--out", cli_out, "--max-frames", 2, "--threads", 1,
        "--segmenter", "ground-truth")
    for fid in ("000001", "000002"):
        assert (py_out / f"{fid}.ply").read_bytes() == (cli_out / f"{fid}.ply").read_bytes()
        assert (py_out / f"{fid}-instances.png").read_bytes() == (cli_out / f"{fid}-instances.png").read_bytes()
    report = objrecon.evaluate(src.description.split()[2], cli_out)
    cli("eval", "--input", src.description.split()[2], "--recon", cli_out, "--out", tmp_path / "eval")
    assert json.loads(report.to_json()) == json.loads((tmp_path / "eval" / "eval.json").read_text())
    assert report.frames_evaluated == 2
    assert [row.name for row in report.objects] == [
        "002_master_chef_can", "003_cracker_box", "004_sugar_box", "006_mustard_bottle"]
    assert report.mean.seg_rel_pct < 10 and report.mean.coverage_pct > 80
    assert report.segmentation.mean_iou_all == pytest.approx(1.0)
