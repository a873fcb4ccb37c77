#include "cmd_view.hpp"
#include "segmenters.hpp"

#include <chrono>
#include <cstdint>
#include <memory>
#include <cstdio>
#include <exception>
#include <mutex>
#include <thread>

#include "cmd_record.hpp"
#include "cmd_render.hpp"
#include "objrecon/segment/geometric.hpp"
#include "objrecon/segment/ground_truth.hpp"
#include "objrecon/fusion/fuser.hpp"
#include "objrecon/viz/fused_scene.hpp"
#include "objrecon/viz/scene.hpp"
#ifdef OBJRECON_VIZ_HAVE_GLFW
#include "objrecon/viz/viewer.hpp"
#endif

namespace objrecon::app {

#ifdef OBJRECON_VIZ_HAVE_GLFW

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

struct PipelineResult {
  std::size_t frames = 0;
  double compute_ms = 0;
  std::string error;
};

/// --fuse: the fused models so far (world = first camera), the camera path with the current
/// frustum, and the frame's image with its masks.
viz::VizScene fused_view(const fusion::Fuser& fuser, const Frame& f, const FrameReconstruction& rec) {
  viz::VizScene s;
  s.frame_id = f.id;
  s.image = f.color;
  s.intrinsics = f.intrinsics;
  s.masks = rec.instances;
  for (std::size_t i = 0; i < fuser.objects().size(); ++i) {
    const fusion::FusedObject& ob = fuser.objects()[i];
    viz::VizObject v;
    v.id = static_cast<std::uint16_t>(ob.id);
    v.class_id = ob.class_id;
    v.label = (ob.class_name.empty() ? "" : ob.class_name + " ") + "#" + std::to_string(ob.id);
    for (const auto& p : fuser.points(i)) {  // object frame -> world, at the object's current pose
      ObjectPoint q;
      q.p = (ob.T_world_obj * p.p.cast<double>()).cast<float>();
      q.color = p.color;
      q.instance = v.id;
      v.kept.push_back(q);
    }
    v.centroid = viz::centroid_of(v.kept);
    s.objects.push_back(std::move(v));
  }
  s.lines = viz::camera_path_lines(fuser.trajectory(), SIZE_MAX, f.intrinsics, f.depth.width, f.depth.height);
  return s;
}

/// The producer: read -> segment -> VJTR -> BCC-Drop (-> fusion) -> mailbox, never waiting for
/// the viewer. With --fuse the recording plays forward only (no seeking back).
void pipeline_loop(io::FrameSource& src, const segment::InstanceSegmenter& seg, const ViewCliOptions& o,
                   viz::LatestMailbox<viz::ViewerFrame>& box, viz::PlaybackControl& ctl, PipelineResult& res) {
  std::unique_ptr<fusion::Fuser> fuser;
  if (o.fuse) {
    fusion::FusionParams fp;
    fp.track_static_only = o.track != "all";
    fuser = std::make_unique<fusion::Fuser>(fp);
  }
  const std::size_t total = src.size().value_or(0);
  const bool live = !src.size().has_value();
  while (!ctl.quit) {
    if (const long long s = ctl.seek.exchange(-1); s >= 0 && !live && !fuser)
      src.seek(std::min(static_cast<std::size_t>(s), total ? total - 1 : 0));
    if (ctl.paused && ctl.steps <= 0 && !live) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    if (ctl.steps > 0) --ctl.steps;
    ctl.set_status("");
    const auto t0 = Clock::now();
    std::optional<Frame> f = src.next();
    if (!f) {
      if (o.loop && !live && !fuser) {
        src.seek(0);
        continue;
      }
      ctl.paused = true;  // End of the recording: keep showing the last frame.
      ctl.set_status("END OF RECORDING (HOME: FIRST FRAME, LEFT: BACK)");
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      continue;
    }
    const double read_ms = ms_since(t0);
    const auto t1 = Clock::now();
    const auto instances = seg.segment(*f);
    const double seg_ms = ms_since(t1);
    const FrameReconstruction rec = reconstruct(*f, instances, o.recon);
    viz::ViewerFrame vf;
    const auto t2 = Clock::now();
    if (fuser) (void)fuser->process(*f, rec);
    vf.scene = fuser ? fused_view(*fuser, *f, rec) : viz::scene_from_reconstruction(*f, rec);
    if (fuser) vf.scene.timings_ms.emplace_back("fuse", ms_since(t2));
    vf.scene.timings_ms.insert(vf.scene.timings_ms.begin(), {{"read", read_ms}, {"segment", seg_ms}, {"vjtr", rec.vjtr_ms},
                                                             {"bcc_drop", rec.bcc_ms}});
    vf.index = f->index;
    vf.total = total;
    ctl.current = static_cast<long long>(f->index);
    res.compute_ms += seg_ms + rec.vjtr_ms + rec.bcc_ms;
    ++res.frames;
    box.put(std::move(vf));
  }
}

}  // namespace

int run_view_command(const ViewCliOptions& o) {
  try {
    viz::ViewerParams vp;
    parse_size(o.size, vp.width, vp.height);
    vp.draw.colors = viz::parse_color_mode(o.colors);
    vp.view = viz::parse_view_kind(o.view);
    vp.screenshot = o.screenshot;
    vp.screenshot_bits = o.screenshot_bits;
    vp.export_dir = o.export_dir;
    vp.max_seconds = o.seconds;
    vp.title = "objrecon view: " + o.input;
    o.recon.validate();
    auto source = open_input(o.input, o.format, o.depth_scale);
    auto seg = make_segmenter(o.segmenter, *source, o.recon.threads);
    std::fprintf(stderr, "objrecon view: %s\n", source->description().c_str());

    viz::LatestMailbox<viz::ViewerFrame> box;
    viz::PlaybackControl ctl;
    PipelineResult res;
    std::thread pipe([&] {
      try {
        pipeline_loop(*source, *seg, o, box, ctl, res);
      } catch (const std::exception& e) {
        res.error = e.what();
        ctl.set_status("PIPELINE STOPPED: " + res.error);
      }
    });
    viz::ViewerStats st;
    try {
      st = viz::run_viewer(box, ctl, vp);
    } catch (...) {
      ctl.quit = true;
      pipe.join();
      throw;
    }
    pipe.join();
    std::fprintf(stderr,
                 "objrecon view: viewer %.1f FPS (%zu frames in %.1f s); pipeline %zu frames (%.1f ms compute "
                 "each), %zu shown, %zu dropped by the viewer%s%s\n",
                 st.fps, st.frames_drawn, st.seconds, res.frames, res.frames ? res.compute_ms / static_cast<double>(res.frames) : 0.0,
                 st.scenes_shown, st.scenes_dropped, st.screenshot_written ? ", screenshot " : "",
                 st.screenshot_written ? o.screenshot.c_str() : "");
    if (!res.error.empty()) {
      std::fprintf(stderr, "error: %s\n", res.error.c_str());
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

#else

int run_view_command(const ViewCliOptions&) {
  std::fprintf(stderr, "error: this objrecon was built without GLFW (install libglfw3-dev and rebuild)\n");
  return 1;
}

#endif

}  // namespace objrecon::app
