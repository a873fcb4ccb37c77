#include "objrecon/core/reconstruct.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>

namespace objrecon {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// Runs fn(i) for i in [0, n) on up to `threads` threads.
template <typename Fn>
void parallel_for(std::size_t n, int threads, Fn fn) {
  const std::size_t t = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(1, threads)));
  if (t <= 1) {
    for (std::size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> pool;
  std::exception_ptr error;
  std::atomic<bool> failed{false};
  auto work = [&] {
    for (std::size_t i = next++; i < n && !failed; i = next++) {
      try {
        fn(i);
      } catch (...) {
        if (!failed.exchange(true)) error = std::current_exception();
      }
    }
  };
  for (std::size_t k = 1; k < t; ++k) pool.emplace_back(work);
  work();  // the calling thread is one of the t
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace

void ReconstructParams::validate() const {
  vjtr.validate();
  bcc.validate();
  if (threads < 1) throw std::invalid_argument("reconstruct: threads must be >= 1");
  if (uses_estimate(vjtr.depth) && !estimator)
    throw std::invalid_argument("reconstruct: depth mode '" + to_string(vjtr.depth) +
                                "' needs a learned VJTR model (estimator)");
}

FrameReconstruction reconstruct(const Frame& frame, const std::vector<Instance>& instances,
                                const ReconstructParams& params) {
  FrameReconstruction out;
  ReconstructWorkspace ws;
  reconstruct(frame, instances, params, out, ws);
  return out;
}

void reconstruct(const Frame& frame, const std::vector<Instance>& instances, const ReconstructParams& params,
                 FrameReconstruction& out, ReconstructWorkspace& workspace) {
  out.vjtr_ms = out.bcc_ms = 0;
  out.instances.width = frame.depth.width;
  out.instances.height = frame.depth.height;
  out.instances.data.assign(frame.depth.data.size(), 0);
  // Final masks; the earlier instance keeps overlapping pixels. An instance that loses no pixel
  // and has its tight box is used as given; the others are copied and trimmed.
  std::vector<const Instance*> owned;
  std::vector<std::size_t> owned_px;  // pixels of each, the cost estimate for scheduling below
  owned.reserve(instances.size());
  std::vector<Instance> copies(instances.size());  // Sized once: the pointers into it stay valid.
  std::size_t ncopies = 0;
  for (const auto& inst : instances) {
    if (!inst.mask.same_size(frame.depth))
      throw std::invalid_argument("reconstruct: an instance mask differs in size from the frame");
    const BBox box = inst.box.empty() ? mask_bbox(inst.mask) : inst.box;
    std::size_t area = 0, taken = 0;
    for (int v = box.v0; v < box.v1; ++v)
      for (int u = box.u0; u < box.u1; ++u) {
        const std::size_t i = inst.mask.index(u, v);
        if (!inst.mask.data[i]) continue;
        ++(out.instances.data[i] == 0 ? area : taken);
      }
    if (area < params.min_mask_pixels) continue;
    const auto id = static_cast<std::uint16_t>(owned.size() + 1);
    const BBox tight = mask_bbox(inst.mask, box);
    const Instance* m = &inst;
    if (taken > 0 || tight.u0 != inst.box.u0 || tight.v0 != inst.box.v0 || tight.u1 != inst.box.u1 ||
        tight.v1 != inst.box.v1) {
      Instance& c = copies[ncopies++];
      c = inst;
      for (int v = box.v0; v < box.v1; ++v)
        for (int u = box.u0; u < box.u1; ++u) {
          const std::size_t i = c.mask.index(u, v);
          if (c.mask.data[i] && out.instances.data[i] != 0) c.mask.data[i] = 0;  // owned by an earlier instance
        }
      c.box = mask_bbox(c.mask, box);
      m = &c;
    }
    for (int v = box.v0; v < box.v1; ++v)
      for (int u = box.u0; u < box.u1; ++u) {
        const std::size_t i = m->mask.index(u, v);
        if (m->mask.data[i]) out.instances.data[i] = id;
      }
    owned.push_back(m);
    owned_px.push_back(area);
  }
  if (out.objects.size() > owned.size()) out.objects.resize(owned.size());
  for (ObjectReconstruction& o : out.objects) {  // fresh, but keeping the point buffers' capacity
    std::vector<ObjectPoint> points = std::move(o.points), dropped = std::move(o.dropped);
    points.clear();
    dropped.clear();
    o = ObjectReconstruction{};
    o.points = std::move(points);
    o.dropped = std::move(dropped);
  }
  out.objects.resize(owned.size());
  // Largest first, so that the threads finish together (each object's result has its own slot,
  // so the order changes nothing else).
  std::vector<std::size_t> order(owned.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return owned_px[a] > owned_px[b]; });
  if (workspace.vjtr.size() < owned.size()) workspace.vjtr.resize(owned.size());
  if (workspace.results.size() < owned.size()) workspace.results.resize(owned.size());
  std::vector<VjtrResult>& vj = workspace.results;  // slot i: object i (vjtr resets it)

  auto t0 = Clock::now();
  std::vector<DepthEstimate> est;
  if (uses_estimate(params.vjtr.depth)) {
    if (!params.estimator)
      throw std::invalid_argument("reconstruct: depth mode '" + to_string(params.vjtr.depth) + "' needs an estimator");
    if (!owned.empty()) {
      std::vector<Instance> all;
      for (const Instance* m : owned) all.push_back(*m);
      est = params.estimator->estimate(frame, all);
    }
    if (est.size() != owned.size())
      throw std::runtime_error("reconstruct: the depth estimator returned " + std::to_string(est.size()) +
                               " estimates for " + std::to_string(owned.size()) + " instances");
  }
  parallel_for(owned.size(), params.threads, [&](std::size_t k) {
    const std::size_t i = order[k];
    vjtr(frame, *owned[i], static_cast<std::uint16_t>(i + 1), params.vjtr, est.empty() ? nullptr : &est[i],
         workspace.vjtr[i], vj[i]);
  });
  out.vjtr_ms = ms_since(t0);

  t0 = Clock::now();
  parallel_for(owned.size(), params.threads, [&](std::size_t k) {
    const std::size_t i = order[k];
    ObjectReconstruction& o = out.objects[i];
    const Instance& inst = *owned[i];
    o.id = static_cast<std::uint16_t>(i + 1);
    o.class_id = inst.class_id;
    o.class_name = inst.class_name;
    o.score = inst.score;
    o.box = inst.box;
    o.w = vj[i].w;
    o.k = vj[i].k;
    o.recovered = vj[i].recovered;
    o.repaired = vj[i].repaired;
    o.unresolved = vj[i].unresolved;
    o.edge_dropped = vj[i].edge_dropped;
    o.low_confidence = vj[i].low_confidence;
    o.surface_fallback = vj[i].surface_fallback;
    std::vector<Eigen::Vector3f> pts(vj[i].points.size());
    for (std::size_t j = 0; j < pts.size(); ++j) pts[j] = vj[i].points[j].p;
    const BccDropResult b = bcc_drop(pts, params.bcc);
    o.dc = b.dc;
    o.radius = b.radius;
    o.points.reserve(b.kept);
    for (std::size_t j = 0; j < pts.size(); ++j)
      (b.keep[j] ? o.points : o.dropped).push_back(vj[i].points[j]);
    if (params.normalize) {
      std::vector<Eigen::Vector3f> kept(o.points.size());
      for (std::size_t j = 0; j < kept.size(); ++j) kept[j] = o.points[j].p;
      const auto nrm = normalize_minmax(kept);  // Eq. (12)-(14)
      for (std::size_t j = 0; j < kept.size(); ++j) o.points[j].p = nrm[j];
    }
  });
  out.bcc_ms = ms_since(t0);
}

ColorImage segmented_rgb(const Frame& frame, const LabelImage& instances) {
  ColorImage out(frame.color.width, frame.color.height);
  for (std::size_t i = 0; i < out.data.size() && i < instances.data.size(); ++i)
    if (instances.data[i]) out.data[i] = frame.color.data[i];
  return out;
}

}  // namespace objrecon
