#include "segmenters.hpp"

#include <stdexcept>

#include "objrecon/segment/geometric.hpp"
#include "objrecon/segment/ground_truth.hpp"

namespace objrecon::app {

std::unique_ptr<segment::InstanceSegmenter> make_segmenter(const std::string& name,
                                                           const io::FrameSource& source, int threads) {
  if (name == "ground-truth") {
    segment::GroundTruthParams p;
    p.class_names = source.class_names();
    return std::make_unique<segment::GroundTruthSegmenter>(p);
  }
  if (name == "geometric") {
    segment::GeometricParams p;
    p.threads = threads;
    return std::make_unique<segment::GeometricSegmenter>(p);
  }
  throw std::invalid_argument("unknown segmenter '" + name + "' (expected geometric or ground-truth)");
}

}  // namespace objrecon::app
