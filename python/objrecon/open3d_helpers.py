"""Conversion of objrecon points into Open3D point clouds (needs python3-open3d)."""

import numpy as np

_MISSING = (
    "objrecon.to_open3d needs Open3D, which cannot be imported ({}); "
    "install it with `apt-get install python3-open3d` (Debian 12) for /usr/bin/python3"
)


def _open3d():
    try:
        import open3d
    except ImportError as e:
        raise ImportError(_MISSING.format(e)) from e
    return open3d


def _cloud(o3d, points, tensor):
    xyz = np.ascontiguousarray(points["xyz"], dtype=np.float64)
    rgb = np.ascontiguousarray(points["rgb"], dtype=np.float64) / 255.0
    if not tensor:
        pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(xyz))
        pc.colors = o3d.utility.Vector3dVector(rgb)
        return pc
    pc = o3d.t.geometry.PointCloud(o3d.core.Tensor(xyz.astype(np.float32)))
    pc.point.colors = o3d.core.Tensor(rgb.astype(np.float32))
    for name in ("u", "v", "instance", "class_id"):
        pc.point[name] = o3d.core.Tensor(points[name].astype(np.int32).reshape(-1, 1))
    return pc


def to_open3d(result, per_object=True, tensor=False):
    """Open3D point clouds of a Reconstruction (or ObjectReconstruction, or point array).

    per_object=True gives a list with one cloud per object, in result.objects order; False gives
    one cloud of all points. Colours are the points' rgb / 255. tensor=True gives
    open3d.t.geometry.PointCloud, which also carries u, v, instance and class_id per point.
    Raises ImportError with the install command when Open3D is missing.
    """
    o3d = _open3d()
    if isinstance(result, np.ndarray):
        return _cloud(o3d, result, tensor)
    if per_object and hasattr(result, "objects"):
        return [_cloud(o3d, o.points, tensor) for o in result.objects]
    return _cloud(o3d, result.points, tensor)
