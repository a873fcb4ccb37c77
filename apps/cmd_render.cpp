#include "cmd_render.hpp"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <exception>
#include <stdexcept>

#include "objrecon/core/reconstruct.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/io/image_io.hpp"
#include "objrecon/viz/fused_scene.hpp"
#include "objrecon/viz/offscreen.hpp"

namespace objrecon::app {

void parse_size(const std::string& s, int& width, int& height) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w <= 0 || h <= 0)
    throw std::invalid_argument("bad size '" + s + "' (expected WxH, e.g. 1280x480)");
  width = w;
  height = h;
}

namespace {

/// --fused: the fused models in the world frame with the camera path up to the frame, and the
/// frame's image (with its masks) beside them.
int render_fused(const RenderCliOptions& o, const Frame& frame, viz::DrawOptions d, int w, int h) {
  viz::VizScene scene = viz::load_fused_run(o.fused, o.frame_given ? o.frame : SIZE_MAX);
  scene.image = frame.color;
  const auto masks = std::filesystem::path(o.fused) / (frame.id + "-instances.png");
  std::error_code ec;
  if (o.frame_given && std::filesystem::is_regular_file(masks, ec)) scene.masks = io::read_label_png16(masks);
  if (!(scene.intrinsics.fx > 0)) scene.intrinsics = frame.intrinsics;
  d.point_size_m = 0.003f;  // the fused points lie about one 2 mm voxel apart
  const viz::Layout lay = viz::layout_for(scene.image.width, scene.image.height, d.show_image, w, h);
  d.camera = viz::fused_camera(scene, static_cast<float>(lay.view_w) / static_cast<float>(h));
  if (o.view != "orbit") d.camera = viz::camera_for(viz::parse_view_kind(o.view), scene,
                                                    static_cast<float>(lay.view_w) / static_cast<float>(h));
  d.overlay = {"FUSED, WORLD FRAME (FIRST CAMERA)", "CAMERA PATH TO FRAME " + scene.frame_id,
               std::to_string(scene.objects.size()) + " OBJECTS  " + std::to_string(scene.point_count()) + " POINTS"};
  viz::OffscreenRenderer r(w, h);
  io::write_color_png(o.out, viz::posterize(r.render(scene, d), o.bits));
  std::fprintf(stderr, "objrecon render: fused %s (%zu objects, path to frame %s) -> %s\n", o.fused.c_str(),
               scene.objects.size(), scene.frame_id.c_str(), o.out.c_str());
  return 0;
}

}  // namespace

int run_render_command(const RenderCliOptions& o) {
  try {
    int w = 0, h = 0;
    parse_size(o.size, w, h);
    if (o.bits < 1 || o.bits > 8) throw std::invalid_argument("--bits must be within [1, 8]");
    viz::DrawOptions d;
    const viz::ViewKind view = viz::parse_view_kind(o.view);
    d.colors = viz::parse_color_mode(o.colors);
    io::SourceOptions so;
    so.path = o.input;
    so.format = io::parse_format(o.format);
    so.depth_scale = o.depth_scale;
    auto source = io::open_source(so);
    if (const auto n = source->size(); n && o.frame >= *n)
      throw std::out_of_range(o.input + ": no frame " + std::to_string(o.frame) + " (the recording has " +
                              std::to_string(*n) + ")");
    source->seek(o.frame);
    const auto frame = source->next();
    if (!frame) throw std::out_of_range(o.input + ": no frame " + std::to_string(o.frame));
    if (!o.fused.empty()) return render_fused(o, *frame, d, w, h);
    viz::VizScene scene;
    if (!o.recon.empty()) {
      scene = viz::load_recon_frame(o.recon, *frame);
    } else {  // segment and reconstruct this frame with the default pipeline parameters
      const ReconstructParams params;
      const auto seg = make_segmenter(o.segmenter, *source, params.threads);
      scene = viz::scene_from_reconstruction(*frame, reconstruct(*frame, seg->segment(*frame), params));
    }
    d.point_size_m = viz::point_size_for(scene, d.point_size_m);
    const viz::Layout lay = viz::layout_for(scene.image.width, scene.image.height, d.show_image, w, h);
    d.camera = viz::camera_for(view, scene, static_cast<float>(lay.view_w) / static_cast<float>(h));
    d.overlay = {"FRAME " + scene.frame_id, std::to_string(scene.objects.size()) + " OBJECTS  " +
                                                std::to_string(scene.point_count()) + " POINTS",
                 o.view + " VIEW"};
    viz::OffscreenRenderer r(w, h);
    io::write_color_png(o.out, viz::posterize(r.render(scene, d), o.bits));
    std::fprintf(stderr, "objrecon render: frame %s (%zu objects) -> %s\n", scene.frame_id.c_str(),
                 scene.objects.size(), o.out.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

}  // namespace objrecon::app
