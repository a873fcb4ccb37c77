// Wavefront OBJ meshes (io::read_obj): every returned index must be inside its list.
#include "fuzz_file.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/io/mesh_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = objrecon::fuzz::write_input("mesh.obj", data, size);
  try {
    const auto mesh = objrecon::io::read_obj(path);
    const auto nv = static_cast<int>(mesh.vertices.size());
    const auto nt = static_cast<int>(mesh.uvs.size());
    if (mesh.faces.empty()) std::abort();
    if (!mesh.face_uvs.empty() && mesh.face_uvs.size() != mesh.faces.size()) std::abort();
    for (std::size_t i = 0; i < mesh.faces.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        if (mesh.faces[i](k) < 0 || mesh.faces[i](k) >= nv) std::abort();
        if (!mesh.face_uvs.empty() && (mesh.face_uvs[i](k) < 0 || mesh.face_uvs[i](k) >= nt))
          std::abort();
      }
    }
  } catch (const objrecon::io::IoError&) {
  }
  return 0;
}
