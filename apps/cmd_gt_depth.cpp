#include "cmd_gt_depth.hpp"

#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "objrecon/eval/evaluate.hpp"
#include "objrecon/eval/recon_reader.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/io/image_io.hpp"
#include "objrecon/io/mesh_io.hpp"
#include "progress.hpp"

namespace objrecon::app {

int run_gt_depth_command(const GtDepthCliOptions& o) {
  ProgressBar bar("frames");
  try {
    if (!(o.factor_depth > 0 && o.factor_depth <= 65535.0 / 0.1))
      throw std::invalid_argument("--factor-depth must be in (0, 655350]");
    io::SourceOptions so;
    so.path = o.input;
    so.format = io::parse_format(o.format);
    auto source = io::open_source(so);
    const auto models = source->models_dir();
    const auto names = source->class_names();
    if (!models || names.empty())
      throw std::invalid_argument(o.input + ": scene has no models/ folder");
    eval::check_models(*models, names);  // an oversized model is refused before a frame is read
    std::map<int, TriangleMesh> meshes;
    std::filesystem::create_directories(o.out);
    const std::size_t total = source->size().value_or(0);
    std::size_t done = 0;
    while (auto frame = source->next()) {
      std::vector<const TriangleMesh*> ptrs;
      for (const auto& pose : frame->gt_poses) {
        const int c = pose.class_id;
        if (c <= 0 || static_cast<std::size_t>(c) >= names.size())
          throw std::invalid_argument(o.input + ": frame " + frame->id + ": class id " +
                                      std::to_string(c) + " has no model");
        auto it = meshes.find(c);
        if (it == meshes.end())
          it = meshes.emplace(c, io::read_obj(*models / names[c] / "textured_simple.obj")).first;
        ptrs.push_back(&it->second);
      }
      const RenderResult gt =
          eval::render_ground_truth(*frame, ptrs, frame->depth.width, frame->depth.height);
      const std::filesystem::path dir(o.out);
      io::write_depth_png16(dir / (frame->id + "-depth-gt.png"), gt.depth, o.factor_depth);
      io::write_label_png16(dir / (frame->id + "-owner-gt.png"), gt.owner);
      bar.update(++done, total);
    }
    bar.finish();
    if (done == 0) throw std::runtime_error(o.input + ": no frames");
    std::fprintf(stderr, "wrote %zu frames to %s\n", done, o.out.c_str());
    return 0;
  } catch (const std::exception& e) {
    bar.finish();
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

}  // namespace objrecon::app
