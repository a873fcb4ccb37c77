// The office layout on the shared textured YCB models: every labelled object stands on a support
// (floor, desk top, shelf board) and the furniture is unlabelled; same seed, same room; and the
// geometric segmenter on rendered rooms, with the labels as the oracle (fixed seeds that were
// never used to tune it: they are not among scripts/measure-office's TUNED seeds).
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "objrecon/segment/geometric.hpp"
#include "objrecon/synth/frame.hpp"
#include "objrecon/synth/office.hpp"
#include "test_data.hpp"

using namespace objrecon;
using namespace objrecon::synth;

namespace {

constexpr const char* kModels = "ycbv/models-textured";

const std::vector<TexturedModel>& models() {
  static const std::vector<TexturedModel> m = load_textured_models(objrecon::testing::data_dir() / kModels, 2);
  return m;
}

OfficeParams office(std::uint64_t seed) {
  OfficeParams p;
  p.models_dir = objrecon::testing::data_dir() / kModels;
  p.seed = seed;
  p.frames = 1;
  return p;
}

Eigen::AlignedBox3d bounds(const SceneObject& o) {
  Eigen::AlignedBox3d b;
  for (const auto& v : o.mesh.vertices) b.extend(o.T_world_obj * v.cast<double>());
  return b;
}

}  // namespace

TEST(SynthOffice, EveryLabelledObjectStandsOnASupportAndFurnitureIsUnlabelled) {
  OBJRECON_REQUIRE_DATA(kModels);
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    const Scene s = build_office_scene(models(), office(seed));
    std::vector<Eigen::AlignedBox3d> tops;  // desk and shelf boxes: their tops are supports
    std::set<std::string> kinds;
    std::size_t labelled = 0;
    for (const auto& o : s.objects) {
      if (o.class_id > 0) {
        EXPECT_EQ(o.class_id, static_cast<int>(++labelled)) << "labelled objects come first, ids 1..n";
        continue;
      }
      kinds.insert(o.kind);
      if (o.kind == "desk" || o.kind == "shelf") tops.push_back(bounds(o));
    }
    EXPECT_GE(labelled, 5u);
    for (const char* k : {"desk", "shelf", "chair", "floor", "wall"}) EXPECT_TRUE(kinds.count(k)) << k;
    std::map<std::string, int> on;  // which support each object stands on
    for (std::size_t i = 0; i < labelled; ++i) {
      const Eigen::AlignedBox3d b = bounds(s.objects[i]);
      if (i > 0) {
        EXPECT_LT(s.objects[i - 1].class_name, s.objects[i].class_name);
      }
      std::string where = b.min().z() > -1e-6 && b.min().z() < 1e-3 ? "floor" : "";
      for (const auto& t : tops) {
        const Eigen::Vector3d c = b.center();
        if (std::abs(b.min().z() - t.max().z()) < 1e-3 && c.x() > t.min().x() && c.x() < t.max().x() &&
            c.y() > t.min().y() && c.y() < t.max().y()) {
          where = t.max().z() > 0.65 && t.max().z() < 0.8 && t.sizes().x() > 1.0 ? "desk" : "shelf";
        }
      }
      EXPECT_FALSE(where.empty()) << "seed " << seed << ": " << s.objects[i].class_name << " floats at z "
                                  << b.min().z();
      ++on[where];
    }
    EXPECT_GE(on["desk"], 3) << "seed " << seed;
    EXPECT_GE(on["shelf"] + on["floor"], 2) << "seed " << seed;
  }
}

TEST(SynthOffice, SameSeedSameRoomOtherSeedOtherRoom) {
  OBJRECON_REQUIRE_DATA(kModels);
  const Scene a = build_office_scene(models(), office(7)), b = build_office_scene(models(), office(7));
  const Scene c = build_office_scene(models(), office(8));
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_TRUE(a.objects[i].T_world_obj.isApprox(b.objects[i].T_world_obj));
  }
  EXPECT_FALSE(a.T_cam_world[0].isApprox(c.T_cam_world[0]));
}

TEST(SynthOffice, ParamsAreValidated) {
  OfficeParams p = office(1);
  EXPECT_NO_THROW(p.validate());
  p.desk_objects_min = 5;
  p.desk_objects_max = 2;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = office(1);
  p.models_dir.clear();
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

// The labels are the oracle: one-to-one matches at IoU >= 0.5 between the segmenter's masks and
// the objects with at least 150 visible pixels (the poses synth writes).
TEST(SynthOffice, GeometricSegmenterFindsTheObjectsOfUntunedRooms) {
  OBJRECON_REQUIRE_DATA(kModels);
  SensorParams sensor;
  sensor.kind = SensorKind::Xtion;
  double iou_sum = 0;
  std::size_t gt = 0, predicted = 0, matched = 0;
  for (const std::uint64_t seed : {21u, 22u}) {
    const Scene s = build_office_scene(models(), office(seed));
    const SynthFrame f = render_frame(s, 0, sensor, seed);
    Frame frame;
    frame.color = f.color;
    frame.depth = f.depth;
    frame.intrinsics = f.K;
    const auto inst = segment::GeometricSegmenter().segment(frame);
    std::map<std::uint16_t, std::size_t> area;
    for (const auto c : f.label.data) ++area[c];
    std::vector<char> used(inst.size(), 0);
    for (const auto& [c, n] : area) {
      if (c == 0 || n < 150) continue;
      ++gt;
      double best = 0;
      std::size_t arg = inst.size();
      for (std::size_t k = 0; k < inst.size(); ++k) {
        std::size_t inter = 0, uni = 0;
        for (std::size_t i = 0; i < f.label.data.size(); ++i) {
          const bool a = inst[k].mask.data[i] != 0, b = f.label.data[i] == c;
          inter += a && b;
          uni += a || b;
        }
        const double iou = uni ? static_cast<double>(inter) / static_cast<double>(uni) : 0.0;
        if (!used[k] && iou > best) best = iou, arg = k;
      }
      if (best >= 0.5) {
        used[arg] = 1;
        ++matched;
        iou_sum += best;
      }
    }
    predicted += inst.size();
  }
  ASSERT_GT(gt, 8u);
  const double mean_iou = iou_sum / static_cast<double>(gt);
  const double precision = static_cast<double>(matched) / static_cast<double>(std::max<std::size_t>(predicted, 1));
  RecordProperty("mean_iou", std::to_string(mean_iou));
  RecordProperty("precision", std::to_string(precision));
  // Measured 0.567 / 0.625 on these rooms (issue 12 asks 0.75 / 0.85: not reached yet, see README).
  EXPECT_GE(mean_iou, 0.54) << "mean IoU " << mean_iou << ", gt " << gt << ", matched " << matched;
  EXPECT_GE(precision, 0.60) << "precision " << precision << ", predicted " << predicted << ", matched " << matched;
}
