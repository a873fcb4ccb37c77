"""NumPy in and out: views of C++-owned buffers (no copies), their dtype, and bad inputs."""

import gc

import numpy as np
import pytest

import objrecon


@pytest.fixture
def frame(scene):
    return scene("0001")[0]


def test_points_are_views_of_the_result(frame):
    r = objrecon.reconstruct(frame, threads=1)
    a, b = r.points, r.points
    assert a.base is r and np.shares_memory(a, b), "two reads of r.points must view one C++ buffer"
    assert a.dtype == objrecon.point_dtype() and a.dtype.itemsize == 24
    assert a["xyz"].shape == (len(r), 3) and a["xyz"].dtype == np.float32
    assert a["rgb"].shape == (len(r), 3) and a["rgb"].dtype == np.uint8
    assert not a.flags.writeable
    with pytest.raises(ValueError):
        a["xyz"][0] = 0
    o = r.objects[0]
    assert o.points.base is o and np.shares_memory(o.points, o.points)
    assert r.instances.base is r and r.instances.dtype == np.uint16 and r.instances.shape == (480, 640)


def test_views_keep_the_result_alive(frame):
    r = objrecon.reconstruct(frame, threads=1)
    pts, obj_pts, copy = r.points, r.objects[1].points, r.points.copy()
    obj_copy = obj_pts.copy()
    del r
    gc.collect()
    np.testing.assert_array_equal(pts, copy)
    np.testing.assert_array_equal(obj_pts, obj_copy)


def test_points_know_pixel_instance_and_class(scene):
    src = scene("0002")
    frame = src[0]
    r = objrecon.reconstruct(frame, segmenter="ground-truth", segmenter_params={"class_names": src.class_names})
    p = r.points
    # every point sits on its own instance's mask pixel and carries that object's class
    np.testing.assert_array_equal(r.instances[p["v"], p["u"]], p["instance"])
    ids = {o.id: o.class_id for o in r.objects}
    np.testing.assert_array_equal(p["class_id"], [ids[i] for i in p["instance"]])
    np.testing.assert_array_equal(frame.gt_label[p["v"], p["u"]], p["class_id"])
    names = r.point_class_names()
    assert names.shape == (len(p),)
    assert set(names[p["class_id"] == 5]) == {"006_mustard_bottle"}
    # colour is the frame's pixel colour
    np.testing.assert_array_equal(frame.color[p["v"], p["u"]], p["rgb"])


def test_frame_arrays_are_writable_views(frame):
    c1, c2, d = frame.color, frame.color, frame.depth
    assert np.shares_memory(c1, c2) and c1.base is frame and d.base is frame
    assert c1.shape == (480, 640, 3) and c1.dtype == np.uint8 and d.dtype == np.float32
    assert objrecon.reconstruct(frame, threads=1).points.size > 0
    d[:] = 0  # filled in place: the next call sees it
    assert objrecon.reconstruct(frame, threads=1).points.size == 0


def test_frame_from_arrays(frame):
    f = objrecon.Frame(np.asarray(frame.color), np.asarray(frame.depth), frame.K, id="x")
    np.testing.assert_array_equal(f.color, frame.color)
    np.testing.assert_array_equal(f.depth, frame.depth)
    assert not np.shares_memory(f.color, frame.color)  # the core's images own their pixels: one copy in
    assert f.id == "x" and f.intrinsics.fx == frame.intrinsics.fx


def test_non_contiguous_input_is_accepted(frame):
    color = np.asfortranarray(frame.color)
    assert not color.flags.c_contiguous
    a = objrecon.reconstruct(color, frame.depth, frame.K, threads=1)
    b = objrecon.reconstruct(frame, threads=1)
    np.testing.assert_array_equal(a.points, b.points)


def test_bad_inputs_raise(frame):
    color, depth, K = frame.color, frame.depth, frame.K
    with pytest.raises(ValueError, match="8-bit depth"):
        objrecon.reconstruct(color, np.zeros((480, 640), np.uint8), K)
    with pytest.raises(ValueError, match="color is 640x480 but depth is 320x240"):
        objrecon.reconstruct(color, np.zeros((240, 320), np.float32), K)
    with pytest.raises(ValueError, match="uint8"):
        objrecon.reconstruct(color.astype(np.float32), depth, K)
    with pytest.raises(ValueError, match=r"shape \(H, W, 3\)"):
        objrecon.reconstruct(color[..., 0], depth, K)
    with pytest.raises(ValueError, match="non-finite"):
        objrecon.reconstruct(color, depth, [[np.nan, 0, 320], [0, 500, 240], [0, 0, 1]])
    with pytest.raises(ValueError, match="non-positive focal length"):
        objrecon.Intrinsics(0, 500, 320, 240)
    with pytest.raises(ValueError, match="3x3"):
        objrecon.reconstruct(color, depth, np.eye(2))
    with pytest.raises(ValueError, match=r"masks\[0\] is 320x240 but the frame is 640x480"):
        objrecon.reconstruct(frame, masks=[np.ones((240, 320), bool)])
    with pytest.raises(ValueError, match="class_ids: 1 entries for 2 masks"):
        objrecon.reconstruct(frame, masks=np.zeros((2, 480, 640), bool), class_ids=[1])
    with pytest.raises(TypeError, match="pass either a Frame"):
        objrecon.reconstruct(frame, depth, K)
    with pytest.raises(ValueError, match="no label image|gt_label|label"):
        objrecon.reconstruct(objrecon.Frame(color, depth, K), segmenter="ground-truth")
    with pytest.raises(ValueError, match="needs model=PATH"):
        objrecon.segment(frame, segmenter="yolact")
    with pytest.raises(ValueError, match="unknown segmenter 'nope'"):
        objrecon.segment(frame, segmenter="nope")


def test_parameters_map_onto_the_structs():
    p = objrecon.ReconstructParams(vjtr={"stride": 3, "depth": "raw"}, bcc=objrecon.BccDropParams(mode="paper"))
    assert p.vjtr.stride == 3 and p.vjtr.depth == "raw" and p.bcc.mode == "paper" and p.bcc.lambda_ == 2.5
    d = objrecon.VjtrParams()
    assert (d.stride, d.depth, d.selection, d.band_px) == (5, "surface", "stride", 5)  # the C++ defaults
    assert objrecon.GeometricParams(cloud={"step": 4}).cloud.step == 4
    with pytest.raises(TypeError, match="unknown parameter 'strid'"):
        objrecon.VjtrParams(strid=3)
    with pytest.raises(ValueError):
        objrecon.VjtrParams(stride=0)
    with pytest.raises(ValueError, match="surfac"):
        objrecon.VjtrParams(depth="surfac")
    with pytest.raises(ValueError):
        objrecon.BccDropParams(neighbor_fraction=1.5)
    with pytest.raises(ValueError):
        objrecon.ReconstructParams(threads=0)


def test_open_source_errors(tmp_path):
    with pytest.raises(objrecon.IoError) as e:
        objrecon.open_source(str(tmp_path / "missing"))
    assert isinstance(e.value, OSError) and "missing" in str(e.value)
    with pytest.raises(ValueError):
        objrecon.open_source(str(tmp_path), format="png")
