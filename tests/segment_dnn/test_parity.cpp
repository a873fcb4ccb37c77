// Parity with PyTorch: the fixture written by training/make_parity_fixture.py (ctest fixture
// segment_dnn_parity_fixture, docs/yolact.md "Parity fixture"). Without torch the fixture is not
// made: these tests fail under CI=true and are skipped with the reason elsewhere.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <vector>

#include "objrecon/io/image_io.hpp"
#include "objrecon/segment_dnn/deform_conv.hpp"
#include "objrecon/segment_dnn/yolact.hpp"
#include "temp_dir.hpp"
#include "test_data.hpp"

namespace sd = objrecon::segment_dnn;
using nlohmann::json;

namespace {

std::filesystem::path parity_dir() {
  if (const char* env = std::getenv("OBJRECON_PARITY_DIR")) return env;
  return OBJRECON_PARITY_DIR;
}

/// Why the fixture is missing, for the skip / failure message.
std::string missing_reason() {
  const auto dir = parity_dir();
  std::ifstream why(dir / "SKIPPED");
  if (why) {
    std::stringstream ss;
    ss << why.rdbuf();
    return ss.str();
  }
  return "no parity fixture in " + dir.string() +
         " (run through ctest, which makes it with training/make_parity_fixture.py, or set OBJRECON_PARITY_DIR)";
}

#define REQUIRE_PARITY_FIXTURE()                                                         \
  do {                                                                                   \
    if (!std::filesystem::exists(parity_dir() / "model.yolact")) {                        \
      if (::objrecon::testing::in_ci()) FAIL() << "parity fixture missing: " << missing_reason(); \
      GTEST_SKIP() << missing_reason();                                                  \
    }                                                                                    \
  } while (0)

/// A raw little-endian file of `count` elements of T (the fixture's .f32 / .u8 files).
template <typename T>
std::vector<T> read_raw(const std::string& name, std::size_t count) {
  const auto path = parity_dir() / name;
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path.string() + ": cannot open");
  std::vector<T> v(count);
  f.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(count * sizeof(T)));
  if (static_cast<std::size_t>(f.gcount()) != count * sizeof(T) || f.peek() != std::char_traits<char>::eof())
    throw std::runtime_error(path.string() + ": expected " + std::to_string(count * sizeof(T)) + " bytes");
  return v;
}

/// Python's json writes inf / nan as the non-JSON tokens Infinity / NaN (parity.json margins): read them as null.
json read_json(const std::string& name) {
  std::ifstream f(parity_dir() / name);
  if (!f) throw std::runtime_error((parity_dir() / name).string() + ": cannot open");
  std::stringstream ss;
  ss << f.rdbuf();
  std::string text = ss.str();
  for (const std::string tok : {"-Infinity", "Infinity", "NaN"}) {
    for (std::size_t at = text.find(": " + tok); at != std::string::npos; at = text.find(": " + tok, at))
      text.replace(at + 2, tok.size(), "null");
  }
  return json::parse(text);
}

std::size_t count_of(const json& shape) {
  std::size_t n = 1;
  for (const auto& d : shape) n *= d.get<std::size_t>();
  return n;
}

/// A float file described in parity.json "files" (shape).
std::vector<float> fixture_f32(const std::string& name) {
  static const json parity = read_json("parity.json");
  return read_raw<float>(name, count_of(parity.at("files").at(name).at("shape")));
}

/// Max |a - b| <= abs_tol, or <= rel_tol * max|b| where max|b| > 1.
void expect_close(const std::vector<float>& got, const std::vector<float>& want, double abs_tol, double rel_tol,
                  const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  double scale = 0, worst = 0;
  std::size_t at = 0;
  for (float v : want) scale = std::max(scale, static_cast<double>(std::abs(v)));
  for (std::size_t i = 0; i < got.size(); ++i) {
    const double e = std::abs(static_cast<double>(got[i]) - want[i]);
    if (e > worst || std::isnan(e)) {
      worst = e;
      at = i;
    }
  }
  const double tol = std::max(abs_tol, scale > 1 ? rel_tol * scale : 0.0);
  EXPECT_LE(worst, tol) << what << ": worst difference at " << at << " (got " << got[at] << ", want " << want[at]
                        << "), max |want| " << scale;
  std::printf("[parity] %-12s max |diff| %.3g (tolerance %.3g, max |value| %.3g)\n", what.c_str(), worst, tol, scale);
}

sd::YolactSegmenter& segmenter() {
  static sd::YolactSegmenter seg = [] {
    sd::YolactParams p;
    p.model = parity_dir() / "model.yolact";
    p.score_threshold = 0.0f;
    return sd::YolactSegmenter(p);
  }();
  return seg;
}

}  // namespace

TEST(Parity, DeformConvMatchesTorchvision) {
  REQUIRE_PARITY_FIXTURE();
  const json dcn = read_json("parity.json").at("dcn");
  ASSERT_GE(dcn.size(), 2u);
  for (const auto& [name, c] : dcn.items()) {
    const json& files = c.at("files");
    auto load = [&](const char* k) {
      return read_raw<float>(files.at(k).at("file").get<std::string>(), count_of(files.at(k).at("shape")));
    };
    const json& xs = files.at("x").at("shape");
    const json& ws = files.at("w").at("shape");
    sd::DeformConvShape s;
    s.in_channels = xs[1];
    s.height = xs[2];
    s.width = xs[3];
    s.out_channels = ws[0];
    s.kernel_h = ws[2];
    s.kernel_w = ws[3];
    s.stride = c.at("stride");
    s.padding = c.at("padding");
    s.dilation = c.at("dilation");
    ASSERT_EQ(files.at("om").at("shape")[1].get<int>(), 3 * s.taps()) << name;
    ASSERT_EQ(files.at("y").at("shape")[2].get<int>(), s.out_height()) << name;
    const auto x = load("x"), om = load("om"), w = load("w"), b = load("b"), want = load("y");
    std::vector<float> y(want.size());
    sd::deform_conv2d(s, x.data(), om.data(), w.data(), b.data(), y.data());
    expect_close(y, want, 1e-4, 1e-5, "dcn " + name);
  }
}

TEST(Parity, PriorsAndInput) {
  REQUIRE_PARITY_FIXTURE();
  const auto& seg = segmenter();
  std::vector<float> priors;
  for (const auto& p : seg.priors()) priors.insert(priors.end(), {p.cx, p.cy, p.w, p.h});
  expect_close(priors, fixture_f32("priors.f32"), 1e-6, 0, "priors");
  const auto image = objrecon::io::read_color(parity_dir() / "image.png");
  expect_close(seg.preprocess(image), fixture_f32("input.f32"), 1e-4, 0, "input");
}

TEST(Parity, RawOutputs) {
  REQUIRE_PARITY_FIXTURE();
  const auto raw = segmenter().forward(fixture_f32("input.f32"));
  // Float32 rounding differs along a whole network (OpenCV's convolution kernels vs PyTorch's):
  // 2e-4 absolute, or 1e-4 of the largest magnitude where larger (measured 2026-12-15: loc 6.4e-5,
  // conf 1.5e-5, mask 9.4e-5, proto 2.6e-5).
  expect_close(raw.loc, fixture_f32("raw_loc.f32"), 2e-4, 1e-4, "loc");
  expect_close(raw.conf, fixture_f32("raw_conf.f32"), 1e-4, 1e-4, "conf");
  expect_close(raw.mask, fixture_f32("raw_mask.f32"), 2e-4, 1e-4, "mask");
  expect_close(raw.proto, fixture_f32("raw_proto.f32"), 2e-4, 1e-4, "proto");
}

TEST(Parity, MaskIouGraph) {
  REQUIRE_PARITY_FIXTURE();
  const json det = read_json("detections.json");
  const int D = det.at("num_detections");
  expect_close(segmenter().mask_iou(fixture_f32("maskiou_in.f32"), D), fixture_f32("maskiou_out.f32"), 1e-4, 1e-4,
               "maskiou");
}

namespace {

/// Compares detections with detections.json and masks.u8: count, order and classes exact.
void expect_same_detections(const std::vector<sd::YolactDetection>& got, double box_tol, double score_tol,
                            const std::string& what) {
  const json det = read_json("detections.json");
  const json& want = det.at("detections");
  const int W = det.at("frame_width"), H = det.at("frame_height");
  ASSERT_GE(want.size(), 5u) << "the fixture must have >= 5 detections";
  ASSERT_EQ(got.size(), want.size()) << what;
  const std::size_t plane = static_cast<std::size_t>(W) * H;
  const auto masks = read_raw<std::uint8_t>("masks.u8", want.size() * plane);
  double worst_box = 0;
  std::size_t worst_pixels = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    const auto& d = got[i];
    const json& w = want[i];
    EXPECT_EQ(d.det.prior, w.at("prior_index").get<int>()) << what << " detection " << i;
    EXPECT_EQ(d.det.class_index + 1, w.at("class_index").get<int>()) << what << " detection " << i;
    EXPECT_NEAR(d.det.score, w.at("box_score").get<double>(), score_tol) << what << " detection " << i;
    EXPECT_NEAR(d.mask_iou, w.at("maskiou").get<double>(), score_tol) << what << " detection " << i;
    EXPECT_NEAR(d.mask_score, w.at("mask_score").get<double>(), score_tol) << what << " detection " << i;
    const float b[4] = {d.det.box.x1, d.det.box.y1, d.det.box.x2, d.det.box.y2};
    for (int k = 0; k < 4; ++k) {
      const double e = std::abs(b[k] - w.at("box_norm")[static_cast<std::size_t>(k)].get<double>());
      worst_box = std::max(worst_box, e);
      EXPECT_LE(e, box_tol) << what << " detection " << i << " box coordinate " << k;
    }
    ASSERT_EQ(d.mask.width, W);
    ASSERT_EQ(d.mask.height, H);
    std::size_t differ = 0;
    for (std::size_t p = 0; p < plane; ++p) differ += (d.mask.data[p] != 0) != (masks[i * plane + p] != 0);
    worst_pixels = std::max(worst_pixels, differ);
    EXPECT_LE(static_cast<double>(differ), 0.001 * static_cast<double>(plane)) << what << " detection " << i;
  }
  std::printf("[parity] %s: %zu detections, worst box coordinate %.3g, worst mask %zu of %zu pixels differ\n",
              what.c_str(), got.size(), worst_box, worst_pixels, plane);
}

}  // namespace

TEST(Parity, PostprocessOnTorchOutputs) {
  REQUIRE_PARITY_FIXTURE();
  const auto& seg = segmenter();
  sd::RawOutputs raw;
  raw.loc = fixture_f32("raw_loc.f32");
  raw.conf = fixture_f32("raw_conf.f32");
  raw.mask = fixture_f32("raw_mask.f32");
  raw.proto = fixture_f32("raw_proto.f32");
  const json det = read_json("detections.json");
  const auto dets = seg.postprocess(raw, det.at("frame_width"), det.at("frame_height"), 0.0f);
  // PyTorch's own raw outputs: only the post-processing differs, so tight tolerances.
  expect_same_detections(dets, 1e-5, 1e-5, "postprocess(torch outputs)");
}

TEST(Parity, EndToEnd) {
  REQUIRE_PARITY_FIXTURE();
  const auto image = objrecon::io::read_color(parity_dir() / "image.png");
  expect_same_detections(segmenter().detect(image, 0.0f), 1e-3, 1e-4, "detect(image.png)");
  // segment(): detections.json "final" (score threshold 0, empty masks dropped, mask score order).
  objrecon::Frame frame;
  frame.color = image;
  const auto inst = segmenter().segment(frame);
  const json fin = read_json("detections.json").at("final");
  ASSERT_EQ(inst.size(), fin.size());
  for (std::size_t i = 0; i < inst.size(); ++i) {
    EXPECT_EQ(inst[i].class_id, fin[i].at("class_id").get<int>()) << i;
    EXPECT_EQ(inst[i].class_name, fin[i].at("class_name").get<std::string>()) << i;
    EXPECT_NEAR(inst[i].score, fin[i].at("score").get<double>(), 1e-4) << i;
    const json& tb = fin[i].at("tight_box");
    EXPECT_NEAR(inst[i].box.u0, tb[0].get<int>(), 1) << i;
    EXPECT_NEAR(inst[i].box.v0, tb[1].get<int>(), 1) << i;
    EXPECT_NEAR(inst[i].box.u1, tb[2].get<int>(), 1) << i;
    EXPECT_NEAR(inst[i].box.v1, tb[3].get<int>(), 1) << i;
    EXPECT_EQ(inst[i].mask.width, image.width);
  }
}

TEST(Parity, WrongClassCountIsRefused) {
  REQUIRE_PARITY_FIXTURE();
  sd::YolactParams p;
  p.model = parity_dir() / "model.yolact";
  const int n = static_cast<int>(segmenter().metadata().class_names.size());
  p.expected_classes = n + 59;
  try {
    sd::YolactSegmenter seg(p);
    FAIL() << "accepted a model for the wrong number of classes";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), p.model.string() + ": model has " + std::to_string(n) + " classes but the source has " +
                                         std::to_string(n + 59));
  }
}

TEST(Parity, ActivationsAppliedInCppWhenTheGraphDoesNot) {
  REQUIRE_PARITY_FIXTURE();
  // The fixture's graph with metadata saying it applies neither softmax nor tanh: the C++ side
  // applies them on top, so conf = softmax(torch conf) and mask = tanh(torch mask).
  const auto path = parity_dir() / "model.yolact";
  std::ifstream f(path, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const auto file = sd::parse_model_file(bytes.data(), bytes.size(), path.string());
  const std::uint32_t j = bytes[12] | (bytes[13] << 8) | (bytes[14] << 16) | (static_cast<std::uint32_t>(bytes[15]) << 24);
  json meta = json::parse(std::string(bytes.begin() + 16, bytes.begin() + 16 + j));
  meta["conf_activation"] = "none";
  meta["mask_activation"] = "none";
  objrecon::testing::TempDir dir;
  sd::YolactParams p;
  p.model = dir / "no-activations.yolact";
  {
    const auto out = sd::write_model_file_bytes(meta.dump(), file.main_onnx, file.maskiou_onnx);
    std::ofstream o(p.model, std::ios::binary);
    o.write(reinterpret_cast<const char*>(out.data()), static_cast<std::streamsize>(out.size()));
  }
  const sd::YolactSegmenter seg(p);
  const auto raw = seg.forward(fixture_f32("input.f32"));
  auto conf = fixture_f32("raw_conf.f32");
  const int C = seg.metadata().num_classes;
  for (std::size_t r = 0; r < conf.size() / static_cast<std::size_t>(C); ++r) {
    float* row = conf.data() + r * static_cast<std::size_t>(C);
    const float mx = *std::max_element(row, row + C);
    double sum = 0;
    for (int c = 0; c < C; ++c) sum += std::exp(static_cast<double>(row[c] - mx));
    for (int c = 0; c < C; ++c) row[c] = static_cast<float>(std::exp(static_cast<double>(row[c] - mx)) / sum);
  }
  auto mask = fixture_f32("raw_mask.f32");
  for (float& v : mask) v = std::tanh(v);
  expect_close(raw.conf, conf, 1e-4, 1e-4, "softmax(conf)");
  expect_close(raw.mask, mask, 2e-4, 1e-4, "tanh(mask)");
  // detect() applies tanh only to the detections' coefficients: the same result as post-processing
  // forward()'s outputs (tanh applied to every row).
  const auto image = objrecon::io::read_color(parity_dir() / "image.png");
  const auto lazy = seg.detect(image, 0.0f);
  const auto full = seg.postprocess(seg.forward(seg.preprocess(image)), image.width, image.height, 0.0f);
  ASSERT_EQ(lazy.size(), full.size());
  for (std::size_t i = 0; i < lazy.size(); ++i) {
    EXPECT_EQ(lazy[i].det.prior, full[i].det.prior);
    EXPECT_EQ(lazy[i].mask_iou, full[i].mask_iou);
    EXPECT_EQ(lazy[i].mask.data, full[i].mask.data);
  }
}

TEST(Parity, ConcurrentCallsGiveTheSequentialResult) {
  REQUIRE_PARITY_FIXTURE();
  const auto image = objrecon::io::read_color(parity_dir() / "image.png");
  objrecon::Frame frame;
  frame.color = image;
  const auto& seg = segmenter();
  const auto want = seg.segment(frame);
  std::vector<std::vector<objrecon::Instance>> got(4);
  std::vector<std::thread> threads;
  for (auto& g : got) threads.emplace_back([&seg, &frame, &g] { g = seg.segment(frame); });
  for (auto& t : threads) t.join();
  for (const auto& g : got) {
    ASSERT_EQ(g.size(), want.size());
    for (std::size_t i = 0; i < g.size(); ++i) {
      EXPECT_EQ(g[i].class_id, want[i].class_id);
      EXPECT_EQ(g[i].score, want[i].score);
      EXPECT_EQ(g[i].mask.data, want[i].mask.data);
    }
  }
}
