"""objrecon: clean, labelled, metric 3D points of the objects an RGB-D camera sees.

The C++ library (segmentation, VJTR, BCC-Drop, evaluation) with NumPy in and out; see the
"Python" section of the README. Point arrays are structured NumPy views of C++-owned buffers:
xyz float32[3] (metres, camera frame), rgb uint8[3], u, v (source pixel), instance, class_id.
"""

from ._objrecon import *  # noqa: F401,F403  (the bound API)
from ._objrecon import IoError  # noqa: F401
from .open3d_helpers import to_open3d  # noqa: F401
