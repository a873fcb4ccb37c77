// Reconstructs the first frame of a YCB-Video scene with the installed objrecon libraries and
// checks the result against the scene's label image. Usage: consumer SCENE [MIN_OBJECTS]
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "objrecon/core/reconstruct.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/segment/geometric.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: consumer SCENE [MIN_OBJECTS]\n");
    return 2;
  }
  const std::size_t min_objects = argc > 2 ? std::strtoul(argv[2], nullptr, 10) : 1;
  try {
    objrecon::io::SourceOptions so;
    so.path = argv[1];
    auto source = objrecon::io::open_source(so);
    const auto frame = source->next();
    if (!frame || !frame->gt_label) {
      std::fprintf(stderr, "error: %s: no labelled frame\n", argv[1]);
      return 1;
    }
    objrecon::segment::GeometricParams gp;
    gp.threads = 1;
    const objrecon::segment::GeometricSegmenter segmenter(gp);
    const auto rec =
        objrecon::reconstruct(*frame, segmenter.segment(*frame), objrecon::ReconstructParams{});
    std::size_t objects = 0, points = 0, on_labels = 0;
    for (const auto& o : rec.objects) {
      if (o.points.empty()) continue;
      ++objects;
      for (const auto& p : o.points) {
        const bool ok = p.instance == o.id && p.p.z() > 0.2f && p.p.z() < 3.0f &&
                        rec.instances.at(p.u, p.v) == o.id;
        if (!ok) {
          std::fprintf(stderr, "error: object %u: point at pixel (%u, %u) does not belong to it\n",
                       o.id, p.u, p.v);
          return 1;
        }
        ++points;
        if (frame->gt_label->at(p.u, p.v) != 0) ++on_labels;
      }
    }
    const double share =
        points ? static_cast<double>(on_labels) / static_cast<double>(points) : 0.0;
    std::printf("frame %s: %zu objects, %zu points, %.1f %% on labelled objects\n",
                frame->id.c_str(), objects, points, 100.0 * share);
    if (objects < min_objects || share < 0.9) {
      std::fprintf(
          stderr, "error: expected >= %zu objects and >= 90 %% of the points on labelled objects\n",
          min_objects);
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
