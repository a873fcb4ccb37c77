// run --fuse --segment-every 5 on a synthetic kinect2 orbit (exact ground truth, ground-truth
// segmenter on the segmented frames): the carried masks against the ground-truth labels, and
// the fused models against those of --segment-every 1.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "objrecon/eval/fused_eval.hpp"
#include "objrecon/fusion/model_projection.hpp"
#include "objrecon/io/atomic_file.hpp"
#include "objrecon/pipeline/fusion_run.hpp"
#include "objrecon/segment/ground_truth.hpp"
#include "objrecon/synth/generate.hpp"
#include "temp_dir.hpp"

namespace objrecon {
namespace {

struct Carried {
  std::size_t frames = 0, masks = 0;
  double worst_iou = 1, iou_sum = 0;
  std::size_t missed = 0;  ///< GT objects of >= 1000 pixels without a carried mask.
};

eval::FusedEvalReport fused_run(const io::SourceOptions& so, const std::filesystem::path& out, std::size_t every,
                                std::size_t frames, Carried* carried) {
  auto source = io::open_source(so);
  segment::GroundTruthParams gp;
  gp.class_names = source->class_names();
  const segment::GroundTruthSegmenter seg(gp);
  pipeline::RunOptions ro;
  ro.out_dir = out;
  ro.segmenter_name = "ground-truth";
  ro.recon.threads = 2;
  pipeline::FusionRun fusion(fusion::FusionParams{});
  fusion.attach(ro);
  ro.segment_every = every;
  if (carried) {
    const auto inner = ro.carry_masks;
    ro.carry_masks = [&, inner](const Frame& f, std::vector<Instance>& inst) {
      const bool ok = inner(f, inst);
      if (!ok || !f.gt_label) return ok;
      ++carried->frames;
      std::map<int, std::size_t> area;
      for (std::uint16_t c : f.gt_label->data)
        if (c) ++area[c];
      for (const auto& [c, n] : area) {
        MaskImage gt(f.gt_label->width, f.gt_label->height, 0);
        for (std::size_t i = 0; i < gt.size(); ++i) gt.data[i] = f.gt_label->data[i] == c;
        const auto it = std::find_if(inst.begin(), inst.end(), [&](const Instance& x) { return x.class_id == c; });
        if (it == inst.end()) {
          carried->missed += n >= 1000;
          continue;
        }
        ++carried->masks;
        const double iou = fusion::mask_iou(it->mask, gt);
        carried->worst_iou = std::min(carried->worst_iou, iou);
        carried->iou_sum += iou;
      }
      return ok;
    };
  }
  const auto sum = pipeline::run(*source, seg, ro);
  EXPECT_EQ(sum.frames, frames);
  return eval::evaluate_fused(so, out);
}

TEST(FusionRun, SegmentEveryFiveCarriesMasksAndFusesAsWellAsEveryFrame) {
  testing::TempDir tmp;
  synth::SynthParams sp;
  sp.out_dir = tmp / "scene";
  sp.scene.objects = 4;
  sp.scene.frames = 11;
  sp.scene.seed = 3;
  sp.scene.motion = synth::Motion::Orbit;
  sp.threads = 2;
  (void)synth::generate(sp);
  io::SourceOptions so;
  so.path = sp.out_dir;
  const auto every = fused_run(so, tmp / "n1", 1, 11, nullptr);
  Carried c;
  const auto carried = fused_run(so, tmp / "n5", 5, 11, &c);

  // Frames 1-4 and 6-9 are carried; every visible object gets a mask, of IoU >= 0.85 on average
  // (0.89 measured) and >= 0.7 at worst (0.77): a carried mask holds only the surface the
  // model has seen so far.
  EXPECT_EQ(c.frames, 8u);
  EXPECT_GE(c.masks, 8u * 3);
  EXPECT_EQ(c.missed, 0u);
  EXPECT_GE(c.worst_iou, 0.7);
  EXPECT_GE(c.iou_sum / static_cast<double>(c.masks), 0.85);
  std::printf("carried masks: %zu, IoU mean %.3f, worst %.3f\n", c.masks, c.iou_sum / static_cast<double>(c.masks),
              c.worst_iou);
  for (int i = 0; i < 11; ++i) {
    char id[16];
    std::snprintf(id, sizeof id, "%06d", i);
    const auto j = nlohmann::json::parse(io::read_file_bytes(tmp / "n5" / (std::string(id) + ".json")));
    EXPECT_EQ(j["masks"], i % 5 == 0 ? "segmented" : "carried") << id;
    for (const auto& inst : j["instances"]) EXPECT_GE(inst.value("object_id", 0), 1) << id;
  }
  EXPECT_FALSE(nlohmann::json::parse(io::read_file_bytes(tmp / "n1" / "000001.json")).contains("masks"));

  // The fused models: one id per object and no switch, accuracy within 0.1 mm (0.04 measured)
  // and completeness within 13 points (3-10 measured) of segmenting every frame: the surface
  // first seen in a carried frame is not in its mask, so it waits for the next segmented one.
  EXPECT_LT(carried.ate_rmse_m, 2e-3);
  ASSERT_EQ(carried.objects.size(), every.objects.size());
  for (std::size_t i = 0; i < every.objects.size(); ++i) {
    const auto& a = every.objects[i];
    const auto& b = carried.objects[i];
    EXPECT_EQ(b.ids.size(), 1u) << b.class_name;
    EXPECT_EQ(b.switches, 0u) << b.class_name;
    EXPECT_LT(std::abs(b.mean_mm - a.mean_mm), 0.1) << b.class_name;
    EXPECT_GT(b.completeness, a.completeness - 0.13) << b.class_name;
    std::printf("%s: accuracy %.2f / %.2f mm, completeness %.1f / %.1f %% (N=1 / N=5)\n", b.class_name.c_str(),
                a.mean_mm, b.mean_mm, 100 * a.completeness, 100 * b.completeness);
  }
}

TEST(FusionRun, SegmentEveryNeedsMasksToCarry) {
  pipeline::RunOptions ro;
  ro.segment_every = 3;
  EXPECT_THROW(ro.validate(), std::invalid_argument);
  ro.segment_every = 0;
  EXPECT_THROW(ro.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace objrecon
