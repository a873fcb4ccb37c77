// The .yolact container parser on good, corrupt and truncated inputs.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "objrecon/segment_dnn/model_file.hpp"
#include "objrecon/segment_dnn/yolact.hpp"
#include "temp_dir.hpp"

namespace sd = objrecon::segment_dnn;
using nlohmann::json;

namespace {

json good_meta() {
  json j;
  j["format"] = "objrecon-yolact";
  j["version"] = 1;
  j["config"] = "test";
  j["num_classes"] = 3;
  j["class_names"] = {"a_can", "b_box"};
  j["class_ids"] = {4, 9};
  j["input_width"] = 64;
  j["input_height"] = 48;
  j["mean_bgr"] = {103.94, 116.78, 123.68};
  j["std_bgr"] = {57.38, 57.12, 58.40};
  j["priors"] = {{"conv_sizes", {{6, 8}, {3, 4}}},
                 {"aspect_ratios", {1.0, 0.5, 2.0}},
                 {"scales", {{24.0, 30.24}, {48.0}}},
                 {"max_size", 550},
                 {"num_priors", 6 * 8 * 6 + 3 * 4 * 3}};
  j["variances"] = {0.1, 0.2};
  j["mask_dim"] = 32;
  j["proto_height"] = 12;
  j["proto_width"] = 16;
  j["nms"] = {{"conf_thresh", 0.05}, {"nms_thresh", 0.5}, {"top_k", 200}, {"max_num_detections", 100}};
  j["rescore_mask"] = true;
  j["provenance"] = {{"note", "unit test"}};
  return j;
}

std::vector<std::uint8_t> bytes(const json& meta, std::size_t main = 5, std::size_t iou = 3) {
  return sd::write_model_file_bytes(meta.dump(), std::vector<std::uint8_t>(main, 0xAB), std::vector<std::uint8_t>(iou, 0xCD));
}

std::string error_of(const std::vector<std::uint8_t>& b) {
  try {
    (void)sd::parse_model_file(b.data(), b.size(), "m.yolact");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

std::string error_of(const json& meta) { return error_of(bytes(meta)); }

void put_u64(std::vector<std::uint8_t>& b, std::size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
}

}  // namespace

TEST(ModelFile, ParsesAGoodFile) {
  const auto b = bytes(good_meta());
  const auto m = sd::parse_model_file(b.data(), b.size(), "m.yolact");
  EXPECT_EQ(m.meta.num_classes, 3);
  EXPECT_EQ(m.meta.class_names, (std::vector<std::string>{"a_can", "b_box"}));
  EXPECT_EQ(m.meta.class_ids, (std::vector<int>{4, 9}));
  EXPECT_EQ(m.meta.input_width, 64);
  EXPECT_EQ(m.meta.input_height, 48);
  ASSERT_EQ(m.meta.priors.levels.size(), 2u);
  EXPECT_EQ(m.meta.priors.levels[0].conv_h, 6);
  EXPECT_EQ(m.meta.priors.levels[0].conv_w, 8);
  EXPECT_EQ(m.meta.num_priors, 324u);
  EXPECT_FLOAT_EQ(m.meta.variances.size_variance, 0.2f);
  EXPECT_EQ(m.meta.nms.top_k, 200);
  EXPECT_FALSE(m.meta.input_rgb);
  EXPECT_EQ(m.main_onnx, std::vector<std::uint8_t>(5, 0xAB));
  EXPECT_EQ(m.maskiou_onnx, std::vector<std::uint8_t>(3, 0xCD));
  auto rgb = good_meta();
  rgb["channel_order"] = "RGB";
  auto rb = bytes(rgb);
  EXPECT_TRUE(sd::parse_model_file(rb.data(), rb.size(), "m").meta.input_rgb);
  EXPECT_TRUE(m.meta.graph_softmax);
  EXPECT_TRUE(m.meta.graph_tanh);
  auto act = good_meta();
  act["conf_activation"] = "none";
  act["mask_activation"] = "none";
  rb = bytes(act);
  const auto ma = sd::parse_model_file(rb.data(), rb.size(), "m");
  EXPECT_FALSE(ma.meta.graph_softmax);
  EXPECT_FALSE(ma.meta.graph_tanh);
  auto no_iou = good_meta();
  no_iou["rescore_mask"] = false;
  rb = bytes(no_iou, 5, 0);
  EXPECT_TRUE(sd::parse_model_file(rb.data(), rb.size(), "m").maskiou_onnx.empty());
}

TEST(ModelFile, BadMagicAndVersion) {
  auto b = bytes(good_meta());
  b[0] = 'X';
  EXPECT_EQ(error_of(b), "m.yolact: not an objrecon YOLACT model (bad magic)");
  EXPECT_EQ(error_of(std::vector<std::uint8_t>{'O', 'R'}), "m.yolact: not an objrecon YOLACT model (bad magic)");
  b = bytes(good_meta());
  b[8] = 2;
  EXPECT_EQ(error_of(b), "m.yolact: model file version 2 is not supported (expected 1)");
}

TEST(ModelFile, EveryTruncationIsAnError) {
  const auto b = bytes(good_meta());
  for (std::size_t n = 0; n < b.size(); ++n) {
    const std::vector<std::uint8_t> t(b.begin(), b.begin() + static_cast<long>(n));
    const std::string e = error_of(t);
    ASSERT_FALSE(e.empty()) << n;
    EXPECT_TRUE(e.find("truncated") != std::string::npos || e.find("bad magic") != std::string::npos) << n << ": " << e;
  }
  auto longer = b;
  longer.push_back(0);
  EXPECT_EQ(error_of(longer), "m.yolact: corrupt (1 bytes after the end)");
}

TEST(ModelFile, HugeLengthsAreRefusedBeforeAllocating) {
  auto b = bytes(good_meta());
  b[12] = b[13] = b[14] = b[15] = 0xFF;  // J = 4 GiB - 1
  EXPECT_NE(error_of(b).find("metadata length 4294967295 outside"), std::string::npos) << error_of(b);
  b = bytes(good_meta());
  const std::size_t j = good_meta().dump().size();
  put_u64(b, 16 + j, ~0ull);  // A = 2^64 - 1
  EXPECT_NE(error_of(b).find("main graph length"), std::string::npos) << error_of(b);
  put_u64(b, 16 + j, 1000);  // within the limit but longer than the file
  EXPECT_NE(error_of(b).find("truncated (main graph needs 1000 bytes"), std::string::npos) << error_of(b);
  b = bytes(good_meta());
  put_u64(b, 16 + j + 8 + 5, 1ull << 40);
  EXPECT_NE(error_of(b).find("mask-IoU graph length"), std::string::npos) << error_of(b);
  b = bytes(good_meta());
  b[12] = b[13] = b[14] = b[15] = 0;
  EXPECT_NE(error_of(b).find("metadata length 0 outside"), std::string::npos);
  b = bytes(good_meta(), 0, 3);
  EXPECT_NE(error_of(b).find("main graph length 0"), std::string::npos);
}

TEST(ModelFile, BadMetadata) {
  std::string json_text = "{\"format\": ";
  const auto raw = sd::write_model_file_bytes(json_text, {1}, {1});
  EXPECT_NE(error_of(raw).find("m.yolact: bad metadata: not valid JSON"), std::string::npos);
  auto m = good_meta();
  m["format"] = "onnx";
  EXPECT_NE(error_of(m).find("'format'"), std::string::npos);
  m = good_meta();
  m["class_names"] = {"a_can"};
  EXPECT_NE(error_of(m).find("'class_names' has 1 entries, expected num_classes - 1 = 2"), std::string::npos) << error_of(m);
  m = good_meta();
  m["class_ids"] = {4, 4};
  EXPECT_NE(error_of(m).find("'class_ids' has 4 twice"), std::string::npos);
  m = good_meta();
  m.erase("num_classes");
  EXPECT_NE(error_of(m).find("missing field 'num_classes'"), std::string::npos);
  m = good_meta();
  m["num_classes"] = "22";
  EXPECT_NE(error_of(m).find("'num_classes' must be an integer"), std::string::npos);
  m = good_meta();
  m["priors"]["num_priors"] = 325;
  EXPECT_NE(error_of(m).find("'priors.num_priors' does not match"), std::string::npos);
  m = good_meta();
  m["priors"]["scales"] = {{24.0}};
  EXPECT_NE(error_of(m).find("one list per level"), std::string::npos);
  m = good_meta();
  m["std_bgr"] = {1.0, 0.0, 1.0};
  EXPECT_NE(error_of(m).find("'std_bgr' must be > 0"), std::string::npos);
  m = good_meta();
  m["nms"]["top_k"] = 0;
  EXPECT_NE(error_of(m).find("'top_k'"), std::string::npos);
  m = good_meta();
  m["input_width"] = 100000;
  EXPECT_NE(error_of(m).find("'input_width' = 100000 is outside"), std::string::npos);
  EXPECT_NE(error_of(bytes(good_meta(), 5, 0)).find("no mask-IoU graph"), std::string::npos);
  m = good_meta();
  m["variances"] = {0.1};
  EXPECT_NE(error_of(m).find("'variances' must have 2 numbers"), std::string::npos);
  m = good_meta();
  m["conf_activation"] = "sigmoid";
  EXPECT_NE(error_of(m).find("'conf_activation'"), std::string::npos);
  m = good_meta();
  m["mask_activation"] = 1;
  EXPECT_NE(error_of(m).find("'mask_activation'"), std::string::npos);
  m = good_meta();
  m["channel_order"] = "BRG";
  EXPECT_NE(error_of(m).find("'channel_order'"), std::string::npos);
}

TEST(ModelFile, ReadsFromDiskAndNamesThePath) {
  objrecon::testing::TempDir dir;
  const auto path = dir / "model.yolact";
  const auto b = bytes(good_meta());
  {
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  }
  EXPECT_EQ(sd::read_model_file(path).meta.class_names.size(), 2u);
  try {
    (void)sd::read_model_file(dir / "missing.yolact");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "missing.yolact").string() + ": model file does not exist");
  }
}

TEST(YolactSegmenter, ModelErrorsNameTheFile) {
  objrecon::testing::TempDir dir;
  sd::YolactParams p;
  p.model = dir / "none.yolact";
  try {
    sd::YolactSegmenter seg(p);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), p.model.string() + ": model file does not exist");
  }
  // A sound container whose graph is not ONNX.
  p.model = dir / "junk.yolact";
  const auto b = bytes(good_meta());
  {
    std::ofstream f(p.model, std::ios::binary);
    f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  }
  try {
    sd::YolactSegmenter seg(p);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(p.model.string() + ": the main ONNX graph cannot be read by OpenCV DNN", 0), 0u)
        << e.what();
  }
  p.expected_classes = 21;  // the class count is checked before the graphs are read
  try {
    sd::YolactSegmenter seg(p);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), p.model.string() + ": model has 2 classes but the source has 21");
  }
  p.score_threshold = 1.5f;
  EXPECT_THROW(sd::YolactSegmenter{p}, std::invalid_argument);
}
