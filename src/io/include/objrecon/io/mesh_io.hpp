// Wavefront OBJ meshes.
#pragma once

#include <filesystem>

#include "objrecon/core/mesh.hpp"
#include "objrecon/io/input_limits.hpp"

namespace objrecon::io {

/// Reads the `v`, `vt` and `f` lines of an OBJ file (other lines are ignored). Face corners may
/// be `a`, `a/b`, `a/b/c` or `a//c`: vertex index `a` and texture index `b` (normals are
/// ignored). When every corner has a texture index, the mesh gets `uvs` and `face_uvs`;
/// otherwise both stay empty. Indices are 1-based, negative ones count back from the last
/// vertex (texture coordinate) read so far. Polygons are triangulated as fans (a b c,
/// a c d, ...). Throws IoError naming the file and line for a bad number, a face with fewer than
/// three corners or an index outside the vertex (texture coordinate) list, and for a file without faces.
/// Also refused: a file larger than limits.max_mesh_bytes, more than limits.max_mesh_vertices
/// vertices (or texture coordinates) and more than limits.max_mesh_faces triangles.
[[nodiscard]] TriangleMesh read_obj(const std::filesystem::path& path,
                                    const InputLimits& limits = {});

/// The bound read_obj checks before reading: throws IoError when the file is larger than
/// limits.max_mesh_bytes (a missing file is left to read_obj). Lets a command refuse an oversized
/// model before it decodes a frame.
void check_obj(const std::filesystem::path& path, const InputLimits& limits = {});

}  // namespace objrecon::io
