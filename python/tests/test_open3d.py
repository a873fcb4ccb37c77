"""objrecon.to_open3d: Open3D clouds of a reconstruction, and the message when Open3D is missing."""

import sys

import numpy as np
import pytest

import objrecon


@pytest.fixture
def result(scene):
    return objrecon.reconstruct(scene("0000")[0], threads=1)


def test_to_open3d_clouds(result):
    import open3d as o3d  # Debian's python3-open3d, installed by scripts/deps
    clouds = objrecon.to_open3d(result)
    assert len(clouds) == len(result.objects) >= 3
    for c, o in zip(clouds, result.objects):
        assert isinstance(c, o3d.geometry.PointCloud)
        np.testing.assert_array_equal(np.asarray(c.points), o.points["xyz"].astype(np.float64))
        np.testing.assert_allclose(np.asarray(c.colors), o.points["rgb"] / 255.0)
    merged = objrecon.to_open3d(result, per_object=False)
    assert len(merged.points) == len(result.points)
    t = objrecon.to_open3d(result, per_object=False, tensor=True)
    np.testing.assert_array_equal(t.point.instance.numpy()[:, 0], result.points["instance"])
    np.testing.assert_array_equal(t.point.u.numpy()[:, 0], result.points["u"])


def test_to_open3d_without_open3d(result, monkeypatch):
    monkeypatch.setitem(sys.modules, "open3d", None)  # makes `import open3d` raise ImportError
    with pytest.raises(ImportError, match="apt-get install python3-open3d"):
        objrecon.to_open3d(result)


def test_example_script_runs(tmp_path):
    """examples/reconstruct_frame.py end to end on a shared frame (PLY files through Open3D)."""
    import subprocess

    from conftest import DATA, REPO, require

    scene = require(DATA / "ycbv" / "0002")
    p = subprocess.run([sys.executable, str(REPO / "examples" / "reconstruct_frame.py"), "--scene", str(scene),
                        "--segmenter", "ground-truth", "--out", str(tmp_path)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "006_mustard_bottle" in p.stdout
    import open3d as o3d

    plys = sorted(tmp_path.glob("*.ply"))
    assert len(plys) == 6
    assert all(len(o3d.io.read_point_cloud(str(f)).points) > 0 for f in plys)
