// C++ (crop builder + OpenCV DNN) against PyTorch (crops.py + the training checkpoint) for the
// shipped learned-VJTR model on real frame 0002/000001: the fixture data/parity-0002.json is
// written by `python3 -m objrecon_vjtr.parity_fixture` (training/README.md) when the model is
// shipped. Tolerance: crops equal to 1e-4 in every channel sum (z_med to 1e-6 m), network
// outputs to 1e-4 (corrected relative depth, i.e. 5 um; confidence).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "objrecon/io/frame_source.hpp"
#include "objrecon/vjtr_dnn/learned_depth.hpp"
#include "test_data.hpp"

namespace objrecon::vjtr_dnn {
namespace {

const std::filesystem::path kModel =
    std::filesystem::path(OBJRECON_SOURCE_DIR) / "models" / "vjtr-ycbv-r18.vjtr";

std::string fnv1a64(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::uint64_t h = 0xcbf29ce484222325ULL;
  char ch;
  while (in.get(ch)) h = (h ^ static_cast<unsigned char>(ch)) * 0x100000001b3ULL;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

TEST(VjtrParity, CppMatchesPyTorchOnARealFrame) {
  OBJRECON_REQUIRE_DATA("ycbv/0002");
  ASSERT_TRUE(std::filesystem::exists(kModel)) << kModel;
  std::ifstream in(OBJRECON_VJTR_FIXTURE);
  ASSERT_TRUE(in) << OBJRECON_VJTR_FIXTURE;
  const nlohmann::json fx = nlohmann::json::parse(in);
  ASSERT_EQ(fx.at("model_fnv1a64").get<std::string>(), fnv1a64(kModel))
      << "the fixture was made for another model file: rerun objrecon_vjtr.parity_fixture";
  LearnedDepthParams lp;
  lp.model = kModel;
  lp.threads = 1;
  const LearnedDepth net(lp);
  const CropParams cp = net.crop_params();
  ASSERT_EQ(cp.size, fx.at("size").get<int>());

  io::SourceOptions so;
  so.path = testing::data_dir() / "ycbv" / fx.at("scene").get<std::string>();
  auto src = io::open_source(so);
  std::optional<Frame> frame;
  while ((frame = src->next()) && frame->id != fx.at("frame").get<std::string>()) {
  }
  ASSERT_TRUE(frame && frame->gt_label);
  const std::size_t nn = static_cast<std::size_t>(cp.size) * cp.size;
  std::size_t checked = 0;
  for (const auto& o : fx.at("objects")) {
    const int cls = o.at("class_id").get<int>();
    SCOPED_TRACE("class " + std::to_string(cls));
    Instance inst;
    inst.mask = MaskImage(frame->depth.width, frame->depth.height, 0);
    for (std::size_t i = 0; i < inst.mask.data.size(); ++i)
      inst.mask.data[i] = frame->gt_label->data[i] == cls;
    inst.box = mask_bbox(inst.mask);
    const Crop c = build_crop(*frame, inst.mask, inst.box, cp);
    ASSERT_FALSE(c.empty());
    EXPECT_EQ(c.u0, o.at("u0").get<int>());
    EXPECT_EQ(c.v0, o.at("v0").get<int>());
    EXPECT_EQ(c.side, o.at("side").get<int>());
    EXPECT_NEAR(c.z_med, o.at("z_med").get<double>(), 1e-6);
    const auto sums = o.at("channel_sums").get<std::vector<double>>();
    for (int k = 0; k < kCropChannels; ++k) {
      double s = 0;
      for (std::size_t q = 0; q < nn; ++q) s += c.x[static_cast<std::size_t>(k) * nn + q];
      EXPECT_NEAR(s, sums[static_cast<std::size_t>(k)], 1e-4 * std::max(1.0, std::fabs(s)))
          << "channel " << k;
    }
    std::vector<float> input;
    for (int k : net.meta().channels)
      input.insert(input.end(), c.x.begin() + static_cast<std::ptrdiff_t>(k * nn),
                   c.x.begin() + static_cast<std::ptrdiff_t>((k + 1) * nn));
    const std::vector<float> y = net.forward(input, 1);
    const auto cells = o.at("cells").get<std::vector<std::size_t>>();
    const auto rel = o.at("depth_rel").get<std::vector<double>>();
    const auto conf = o.at("confidence").get<std::vector<double>>();
    for (std::size_t s = 0; s < cells.size(); ++s) {
      EXPECT_NEAR(y[cells[s]], rel[s], 1e-4) << "cell " << cells[s];
      EXPECT_NEAR(y[nn + cells[s]], conf[s], 1e-4) << "cell " << cells[s];
    }
    // The batched estimate gives the same numbers as depth = z_med + scale * r.
    const std::vector<DepthEstimate> est = net.estimate(*frame, {inst, inst});
    ASSERT_EQ(est.size(), 2u);
    for (const auto& e : est) {
      ASSERT_EQ(e.n, cp.size);
      for (std::size_t s = 0; s < cells.size(); ++s) {
        EXPECT_NEAR(e.depth[cells[s]], c.z_med + cp.scale_m * rel[s], 1e-5);
        EXPECT_NEAR(e.confidence[cells[s]], conf[s], 1e-4);
      }
    }
    ++checked;
  }
  EXPECT_GE(checked, 5u);
}

}  // namespace
}  // namespace objrecon::vjtr_dnn
