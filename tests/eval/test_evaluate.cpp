// End to end on real data: fake reconstruction folders built from the rendered ground truth
// (exact, scaled, with an extra blob) give known metrics.
#include <gtest/gtest.h>

#include <algorithm>
#include <system_error>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "objrecon/core/camera.hpp"
#include "objrecon/eval/evaluate.hpp"
#include "objrecon/io/atomic_file.hpp"
#include "objrecon/io/cloud_io.hpp"
#include "objrecon/io/image_io.hpp"
#include "objrecon/io/mesh_io.hpp"
#include "temp_dir.hpp"
#include "test_data.hpp"

namespace objrecon::eval {
namespace {

namespace fs = std::filesystem;

using objrecon::testing::TempDir;

io::SourceOptions scene() {
  io::SourceOptions o;
  o.path = objrecon::testing::data_dir() / "ycbv/0001";
  return o;
}

/// Writes FID.{ply,json} and FID-instances.png for the first `frames` frames: one instance per
/// object (id 20 + i) covering its z-buffer pixels with GT points scaled by `scale` about the
/// camera centre, plus an 8x8 blob (id 99, not in FID.json) on the background that matches
/// nothing. The instances have class id 0 and score 1, or their GT class with `with_classes`.
void write_fake_recon(const fs::path& dir, std::size_t frames, float scale, bool with_classes = false) {
  auto src = io::open_source(scene());
  const auto names = src->class_names();
  for (std::size_t f = 0; f < frames; ++f) {
    const Frame fr = *src->next();
    std::vector<TriangleMesh> meshes;
    for (const auto& p : fr.gt_poses) {
      meshes.push_back(io::read_obj(*src->models_dir() / names.at(p.class_id) / "textured_simple.obj"));
    }
    std::vector<const TriangleMesh*> ptrs;
    for (const auto& m : meshes) ptrs.push_back(&m);
    const RenderResult gt = render_ground_truth(fr, ptrs, fr.depth.width, fr.depth.height);
    LabelImage inst(fr.depth.width, fr.depth.height, 0);
    std::vector<ObjectPoint> pts;
    nlohmann::json meta = {{"instances", nlohmann::json::array()},
                           {"units", "metres"},
                           {"stage_ms", {{"read", 9.0}, {"segment", 3.0}, {"vjtr", 2.0}, {"bcc_drop", 1.0}}}};
    for (std::size_t i = 0; i < fr.gt_poses.size(); ++i) {
      const auto id = static_cast<std::uint16_t>(20 + i);
      for (int v = 0; v < inst.height; ++v) {
        for (int u = 0; u < inst.width; ++u) {
          if (gt.owner.at(u, v) != fr.gt_poses[i].class_id) continue;
          inst.at(u, v) = id;
          ObjectPoint p;
          p.p = (scale * backproject(fr.intrinsics, u, v, gt.depth.at(u, v))).cast<float>();
          p.u = static_cast<std::uint16_t>(u);
          p.v = static_cast<std::uint16_t>(v);
          p.instance = id;
          pts.push_back(p);
        }
      }
      const int class_id = with_classes ? fr.gt_poses[i].class_id : 0;
      meta["instances"].push_back({{"id", id}, {"class_id", class_id}, {"class_name", ""}, {"score", 1.0},
                                   {"bbox", {0, 0, 1, 1}}, {"w", 100 + i}, {"k", 20}, {"kept", 18},
                                   {"dropped", 2}});
    }
    for (int v = 0; v < 8; ++v) {
      for (int u = 0; u < 8; ++u) inst.at(u, v) = 99;  // top-left corner: table / background
    }
    io::write_ply(dir / (fr.id + ".ply"), pts);
    io::write_label_png16(dir / (fr.id + "-instances.png"), inst);
    io::write_text_atomic(dir / (fr.id + ".json"), meta.dump());
  }
}

EvalParams default_params() { return {}; }

TEST(EvaluateRealData, ExactPointsGiveZeroErrorFullCoverageAndCountsFrames) {
  OBJRECON_REQUIRE_DATA("ycbv/0001");
  const TempDir tmp("exact");
  const fs::path& dir = tmp.path();
  write_fake_recon(dir, 2, 1.0f);
  std::size_t calls = 0, last_done = 0, last_total = 0;
  const EvalReport r = evaluate(scene(), dir, default_params(), [&](std::size_t d, std::size_t t) {
    ++calls;
    last_done = d;
    last_total = t;
  });
  EXPECT_EQ(calls, 20u);
  EXPECT_EQ(last_done, 20u);
  EXPECT_EQ(last_total, 20u);
  EXPECT_EQ(r.frames_evaluated, 2u);
  EXPECT_EQ(r.frames_without_recon, 18u);
  EXPECT_EQ(r.unmatched_predictions, 2u);  // the blob, in each frame
  ASSERT_EQ(r.objects.size(), 4u);
  EXPECT_EQ(r.objects[0].name, "002_master_chef_can");
  for (const ObjectRow& o : r.objects) {
    SCOPED_TRACE(o.name);
    EXPECT_EQ(o.frames, 2u);
    EXPECT_EQ(o.matched, 2u);
    EXPECT_EQ(o.pairs, 48u);
    EXPECT_LT(o.seg_rel_pct, 1e-3);
    EXPECT_LT(o.seg_abs_mm, 1e-2);
    EXPECT_LT(o.p2s_p95_mm, 1e-2);
    EXPECT_GE(o.p2s_max_mm, o.p2s_p95_mm);
    EXPECT_LT(o.p2s_max_mm, 0.5);
    EXPECT_EQ(o.far_pct, 0.0);
    EXPECT_EQ(o.coverage_pct, 100.0);
    EXPECT_GT(o.iou, 0.95);
    EXPECT_DOUBLE_EQ(o.k, 20.0);
    EXPECT_DOUBLE_EQ(o.stage_ms.at("vjtr"), 2.0);
    EXPECT_GT(o.points, 1000u);
  }
  double max_mm = 0;
  for (const ObjectRow& o : r.objects) max_mm = std::max(max_mm, o.p2s_max_mm);
  EXPECT_EQ(r.mean.p2s_max_mm, max_mm);  // the Mean row holds the largest over objects
  EXPECT_DOUBLE_EQ(r.objects[0].w, 100.0);
  EXPECT_DOUBLE_EQ(r.objects[3].w, 103.0);
  EXPECT_DOUBLE_EQ(r.mean.w, 101.5);
  EXPECT_EQ(r.mean.pairs, 4 * 48u);
  EXPECT_DOUBLE_EQ(r.stage_ms.at("segment"), 3.0);

  const std::string md = r.to_markdown();
  EXPECT_NE(md.find("| 004_sugar_box |"), std::string::npos);
  EXPECT_NE(md.find("| **Mean** |"), std::string::npos);
  EXPECT_NE(md.find("T_bcc_drop (ms)"), std::string::npos);
  EXPECT_EQ(md.find("T_read"), std::string::npos);  // only the stages of Table 4
  EXPECT_DOUBLE_EQ(r.stage_ms.at("read"), 9.0);
  const auto j = nlohmann::json::parse(r.to_json());
  EXPECT_EQ(j["objects"].size(), 4u);
  EXPECT_EQ(j["frames"].size(), 8u);
  EXPECT_EQ(j["frames_evaluated"], 2);
  EXPECT_NEAR(j["mean"]["coverage_pct"].get<double>(), 100.0, 1e-12);
  // Histograms hold every point / segment; exact points fall into the first bin.
  EXPECT_EQ(r.p2s_hist_mm.total(), r.mean.points);
  EXPECT_EQ(r.p2s_hist_mm.counts.at(0), r.mean.points);
  EXPECT_EQ(r.seg_rel_hist_pct.total(), r.mean.pairs);
  EXPECT_EQ(r.seg_rel_hist_pct.counts.at(0), r.mean.pairs);
  EXPECT_EQ(j["histograms"]["p2s_mm"]["counts"].size(), 40u);
  EXPECT_EQ(j["histograms"]["seg_rel_pct"]["bin_width"].get<double>(), 1.0);
}

TEST(EvaluateRealData, ScaledPointsGiveThatRelativeSegmentError) {
  OBJRECON_REQUIRE_DATA("ycbv/0001");
  const TempDir tmp("scaled");
  const fs::path& dir = tmp.path();
  write_fake_recon(dir, 1, 1.02f);
  const EvalReport r = evaluate(scene(), dir, default_params());
  ASSERT_EQ(r.objects.size(), 4u);
  for (const ObjectRow& o : r.objects) {
    SCOPED_TRACE(o.name);
    EXPECT_EQ(o.pairs, 24u);
    EXPECT_NEAR(o.seg_rel_pct, 2.0, 1e-3);
    EXPECT_GT(o.seg_abs_mm, 0.02 * 20.0 - 1e-6);  // every L_gt >= 20 mm
    EXPECT_GT(o.p2s_mean_mm, 1.0);                // moved by 2 % of ~0.8 m, mostly along the view ray
    EXPECT_EQ(o.coverage_pct, 100.0);
  }
  EXPECT_NEAR(r.mean.seg_rel_pct, 2.0, 1e-3);
}

TEST(EvaluateRealData, SegmentationMetricsOfZBufferMasks) {
  OBJRECON_REQUIRE_DATA("ycbv/0001");
  for (const bool with_classes : {false, true}) {
    SCOPED_TRACE(with_classes ? "with classes" : "class-agnostic");
    const TempDir tmp(with_classes ? "seg-classes" : "seg");
    write_fake_recon(tmp.path(), 2, 1.0f, with_classes);
    const EvalReport r = evaluate(scene(), tmp.path(), default_params());
    const SegmentationReport& s = r.segmentation;
    ASSERT_EQ(s.frames.size(), 2u);
    EXPECT_EQ(s.frames[0].frame_id, "000001");
    EXPECT_EQ(s.totals.gt_objects, 8u);
    EXPECT_EQ(s.totals.predictions, 10u);  // 4 objects and the blob, twice
    EXPECT_EQ(s.totals.matched, 8u);
    EXPECT_DOUBLE_EQ(s.totals.precision(), 0.8);
    EXPECT_DOUBLE_EQ(s.totals.recall(), 1.0);
    // Every object is in both frames: the pooled mean is the mean of the per-object iou column.
    EXPECT_NEAR(s.totals.mean_iou_all(), r.mean.iou, 1e-12);
    EXPECT_NEAR(s.totals.mean_iou_matched(), r.mean.iou, 1e-12);
    EXPECT_GT(s.totals.mean_iou_all(), 0.95);  // z-buffer masks vs label.png
    EXPECT_LT(s.totals.mean_iou_all(), 1.0);
    EXPECT_EQ(s.class_agnostic, !with_classes);
    EXPECT_EQ(s.totals.class_correct, with_classes ? 8u : 0u);
    EXPECT_DOUBLE_EQ(s.ap.ap, with_classes ? 1.0 : 0.0);
    ASSERT_EQ(s.ap.classes.size(), 4u);
    EXPECT_EQ(s.ap.classes[0].name, "002_master_chef_can");
    EXPECT_DOUBLE_EQ(s.ap_agnostic.ap, 1.0);  // the blob has no score: ranked after the 8 objects
    const auto j = nlohmann::json::parse(r.to_json());
    EXPECT_EQ(j.at("segmentation").at("frames").size(), 2u);
    EXPECT_NE(r.to_markdown().find("## Segmentation"), std::string::npos);
  }
}

TEST(EvaluateRealData, BadInputsThrowWithTheFileName) {
  OBJRECON_REQUIRE_DATA("ycbv/0001");
  EXPECT_THROW((void)evaluate(scene(), "/nonexistent/recon", default_params()), io::IoError);
  const TempDir tmp_empty("empty");
  const fs::path& empty = tmp_empty.path();
  EXPECT_THROW((void)evaluate(scene(), empty, default_params()), std::runtime_error);
  EvalParams bad;
  bad.pairs = 3;
  EXPECT_THROW((void)evaluate(scene(), empty, bad), std::invalid_argument);
  const TempDir tmp_corrupt("corrupt");
  const fs::path& corrupt = tmp_corrupt.path();
  write_fake_recon(corrupt, 1, 1.0f);
  io::write_text_atomic(corrupt / "000001.json", "{\"instances\": [");
  try {
    (void)evaluate(scene(), corrupt, default_params());
    ADD_FAILURE() << "no exception";
  } catch (const io::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("000001.json"), std::string::npos) << e.what();
  }
  io::write_text_atomic(corrupt / "000001.json", "{\"instances\": [], \"units\": \"normalized\"}");
  try {
    (void)evaluate(scene(), corrupt, default_params());
    ADD_FAILURE() << "no exception";
  } catch (const io::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("normalized"), std::string::npos) << e.what();
  }
  fs::remove(corrupt / "000001.ply");
  io::write_text_atomic(corrupt / "000001.json", "{\"instances\": []}");
  EXPECT_THROW((void)evaluate(scene(), corrupt, default_params()), io::IoError);
}

}  // namespace
}  // namespace objrecon::eval
