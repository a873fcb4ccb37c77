"""Shared fixtures: the real frames of ../shared/data and the objrecon CLI (the oracle).

Missing data or a missing CLI fails under CI=true and skips elsewhere, with the reason.
"""

import os
import pathlib
import subprocess

import numpy as np
import pytest

import objrecon

REPO = pathlib.Path(__file__).resolve().parents[2]
DATA = pathlib.Path(os.environ.get("OBJRECON_DATA_DIR", REPO.parent / "shared" / "data"))
SHIPPED_MODEL = REPO / "models" / "yolact-ycbv-r18l.yolact"


def _missing(what):
    if os.environ.get("CI") == "true":
        pytest.fail(f"{what} is missing")
    pytest.skip(f"{what} is missing; set OBJRECON_DATA_DIR / OBJRECON_CLI or place ../shared beside the repository")


def require(path):
    path = pathlib.Path(path)
    if not path.exists():
        _missing(f"shared data {path}")
    return path


@pytest.fixture
def scene():
    """Opens a YCB-Video scene of ../shared/data/ycbv by name."""

    def open_scene(name):
        return objrecon.open_source(str(require(DATA / "ycbv" / name)))

    return open_scene


@pytest.fixture
def cli():
    """Runs the objrecon CLI; raises with its stderr when it fails."""
    exe = os.environ.get("OBJRECON_CLI", str(REPO / "build" / "apps" / "objrecon"))
    if not os.path.isfile(exe):
        _missing(f"the objrecon CLI {exe}")

    def run(*args):
        p = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
        assert p.returncode == 0, p.stderr
        return p

    return run


PLY_RECORD = np.dtype(
    [("xyz", "<f4", (3,)), ("rgb", "u1", (3,)), ("u", "<u2"), ("v", "<u2"), ("instance", "<u2"), ("class_id", "<u2")]
)


def read_ply(path):
    """The vertices of a PLY written by objrecon (binary little endian, 23-byte records)."""
    data = pathlib.Path(path).read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode()
    n = int(next(line.split()[2] for line in header.splitlines() if line.startswith("element vertex")))
    assert PLY_RECORD.itemsize == 23
    pts = np.frombuffer(data, dtype=PLY_RECORD, offset=end)
    assert len(pts) == n
    return pts


def same_points(a, b):
    """Point-for-point equality of two point arrays, every field."""
    assert len(a) == len(b)
    for f in ("xyz", "rgb", "u", "v", "instance", "class_id"):
        np.testing.assert_array_equal(a[f], b[f], err_msg=f)
