// The .vjtr container: round trip, and every malformed file rejected with a message naming it.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "objrecon/vjtr_dnn/learned_depth.hpp"
#include "objrecon/vjtr_dnn/model_file.hpp"
#include "temp_dir.hpp"

namespace objrecon::vjtr_dnn {
namespace {

const std::string kMeta =
    R"({"format": "objrecon-vjtr", "combo": "DM", "channels": [3, 4, 5, 6], "size": 64, "scale_m": 0.05,
        "clip": 4.0, "stride": 5, "lattice_a": 2, "net": {"depth": 34}, "params": 1234})";

std::string what_of(const std::vector<std::uint8_t>& b) {
  try {
    (void)parse_vjtr_model(b.data(), b.size(), "m.vjtr");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(VjtrModelFile, RoundTrip) {
  const std::vector<std::uint8_t> onnx = {1, 2, 3, 4, 5};
  const auto bytes = write_vjtr_model_bytes(kMeta, onnx);
  const VjtrModelFile f = parse_vjtr_model(bytes.data(), bytes.size(), "m");
  EXPECT_EQ(f.onnx, onnx);
  EXPECT_EQ(f.meta.combo, "DM");
  EXPECT_EQ(f.meta.channels, (std::vector<int>{3, 4, 5, 6}));
  EXPECT_EQ(f.meta.size, 64);
  EXPECT_FLOAT_EQ(f.meta.scale_m, 0.05f);
  EXPECT_EQ(f.meta.depth, 34);
  EXPECT_EQ(f.meta.params, 1234u);
}

TEST(VjtrModelFile, RejectsMalformedFiles) {
  const std::vector<std::uint8_t> onnx = {1, 2, 3};
  auto good = write_vjtr_model_bytes(kMeta, onnx);
  auto bad_magic = good;
  bad_magic[0] = 'X';
  EXPECT_EQ(what_of(bad_magic), "m.vjtr: not an objrecon .vjtr model (bad magic)");
  auto truncated = good;
  truncated.pop_back();
  EXPECT_EQ(what_of(truncated), "m.vjtr: truncated (graph)");
  auto trailing = good;
  trailing.push_back(0);
  EXPECT_EQ(what_of(trailing), "m.vjtr: trailing bytes after the graph");
  EXPECT_EQ(what_of(std::vector<std::uint8_t>(good.begin(), good.begin() + 20)),
            "m.vjtr: truncated (metadata)");
  auto version = good;
  version[8] = 7;
  EXPECT_EQ(what_of(version), "m.vjtr: unsupported .vjtr version 7");
  EXPECT_NE(
      what_of(write_vjtr_model_bytes("{not json", onnx)).find("m.vjtr: bad metadata: not JSON"),
      std::string::npos);
  auto meta_with = [&](const std::string& from, const std::string& to) {
    std::string m = kMeta;
    m.replace(m.find(from), from.size(), to);
    return what_of(write_vjtr_model_bytes(m, onnx));
  };
  EXPECT_NE(meta_with("[3, 4, 5, 6]", "[4, 5]").find("lacks the depth channel"), std::string::npos);
  EXPECT_NE(meta_with("[3, 4, 5, 6]", "[3, 3]").find("distinct"), std::string::npos);
  EXPECT_NE(meta_with("\"size\": 64", "\"size\": 48").find("multiple of 32"), std::string::npos);
  EXPECT_NE(meta_with("objrecon-vjtr", "yolact").find("\"format\""), std::string::npos);
  // Found with fuzz_vjtr_model (fuzz/found/fuzz_vjtr_model/format-not-a-string.vjtr): a number
  // as "format" escaped as nlohmann's type_error, without the file name.
  EXPECT_EQ(meta_with("\"objrecon-vjtr\"", "1"),
            "m.vjtr: bad metadata: \"format\" is not \"objrecon-vjtr\"");
  EXPECT_NE(meta_with("\"scale_m\": 0.05,", "").find("scale_m"), std::string::npos);
  EXPECT_TRUE(what_of(good).empty());
}

TEST(LearnedDepth, MissingCorruptAndUnloadableModelsNameTheFile) {
  testing::TempDir dir;
  LearnedDepthParams p;
  p.model = dir.path() / "absent.vjtr";
  try {
    LearnedDepth d(p);
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), p.model.string() + ": cannot open the learned VJTR model");
  }
  p.model = dir.path() / "garbage.vjtr";
  std::ofstream(p.model) << "garbage bytes, not a model";
  EXPECT_THROW(
      {
        try {
          LearnedDepth d(p);
        } catch (const std::runtime_error& e) {
          EXPECT_EQ(std::string(e.what()),
                    p.model.string() + ": not an objrecon .vjtr model (bad magic)");
          throw;
        }
      },
      std::runtime_error);
  p.model = dir.path() / "bad-graph.vjtr";
  {
    const auto bytes = write_vjtr_model_bytes(kMeta, std::vector<std::uint8_t>(64, 7));
    std::ofstream(p.model, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()),
               static_cast<std::streamsize>(bytes.size()));
  }
  try {
    LearnedDepth d(p);
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(
                  p.model.string() + ": the ONNX graph cannot be read by OpenCV DNN", 0),
              0u)
        << e.what();
  }
  p.model.clear();
  EXPECT_THROW(LearnedDepth{p}, std::invalid_argument);
}

}  // namespace
}  // namespace objrecon::vjtr_dnn
