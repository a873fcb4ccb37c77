// One frame's reconstruction: VJTR then BCC-Drop for every instance (Algorithm 1, lines 3-26).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "objrecon/core/bcc_drop.hpp"
#include "objrecon/core/types.hpp"
#include "objrecon/core/vjtr.hpp"

namespace objrecon {

struct ReconstructParams {
  VjtrParams vjtr;
  BccDropParams bcc;
  /// Eq. (12)-(14): write min-max normalised coordinates instead of metres. Off by default:
  /// users need metric output.
  bool normalize = false;
  /// Instances with fewer mask pixels are skipped.
  std::size_t min_mask_pixels = 50;
  /// Worker threads over instances; 1 = run on the caller's thread.
  int threads = 1;
  /// Learned VJTR (vjtr.depth == DepthMode::Learned): the estimator run once per frame over all
  /// instances (batched) before VJTR. Required in that mode, unused otherwise.
  std::shared_ptr<const DepthEstimator> estimator;
  void validate() const;  ///< Validates the nested stage parameters too.
};

struct ObjectReconstruction {
  std::uint16_t id = 0;  ///< 1-based, matches ObjectPoint::instance and the instance image.
  int class_id = 0;
  std::string class_name;
  float score = 0;
  BBox box;
  std::size_t w = 0, k = 0;                 ///< Mask pixels; selected pixels.
  std::size_t recovered = 0, repaired = 0, unresolved = 0, edge_dropped = 0;  ///< VJTR counts
  std::size_t low_confidence = 0;           ///< Learned VJTR: dropped for low confidence.
  std::size_t surface_fallback = 0;         ///< Hybrid VJTR: low confidence, depth from the surface.
  std::vector<ObjectPoint> points;          ///< Final points (P_in, or P-bar if normalised).
  std::vector<ObjectPoint> dropped;         ///< BCC-Drop's P_out, metric.
  double dc = 0, radius = 0;                ///< BCC-Drop's d_c and kept radius, metres.
  int object_id = 0;                        ///< Stable object id across frames (multi-frame fusion); 0 = none.
};

struct FrameReconstruction {
  std::vector<ObjectReconstruction> objects;
  LabelImage instances;  ///< Final masks: instance id per pixel, 0 = none.
  double vjtr_ms = 0;    ///< Wall time of VJTR over all instances (learned: estimator included).
  double bcc_ms = 0;     ///< Wall time of BCC-Drop over all instances.
};

/// Reconstructs every instance of a frame. Instances are numbered 1.. in the given order;
/// where masks overlap, the earlier (higher-scoring) instance owns the pixel.
[[nodiscard]] FrameReconstruction reconstruct(const Frame& frame,
                                              const std::vector<Instance>& instances,
                                              const ReconstructParams& params);

/// What reconstruct reuses from frame to frame: one VJTR workspace and result per object slot.
struct ReconstructWorkspace {
  std::vector<VjtrWorkspace> vjtr;
  std::vector<VjtrResult> results;
};

/// reconstruct into `out`, reusing its instance image and its objects' point buffers, and
/// `workspace` (a frame like the last one then allocates none of them). Same result as reconstruct.
void reconstruct(const Frame& frame, const std::vector<Instance>& instances, const ReconstructParams& params,
                 FrameReconstruction& out, ReconstructWorkspace& workspace);

/// The paper's RGB': the frame colour inside the union of the instance masks, black elsewhere.
[[nodiscard]] ColorImage segmented_rgb(const Frame& frame, const LabelImage& instances);

}  // namespace objrecon
