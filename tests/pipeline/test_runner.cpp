// The runner over an in-memory recording: outputs, their agreement, timings, and errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "objrecon/core/camera.hpp"
#include "objrecon/io/cloud_io.hpp"
#include "objrecon/io/image_io.hpp"
#include "objrecon/pipeline/runner.hpp"
#include "objrecon/segment/ground_truth.hpp"
#include "pipeline/fake_source.hpp"

namespace objrecon {
namespace {

namespace fs = std::filesystem;
using testing::FakeSource;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("objrecon_runner_" + name);
  fs::remove_all(d);
  return d;
}

TEST(Runner, WritesConsistentOutputsForEveryFrame) {
  FakeSource src(5, 99);
  segment::GroundTruthSegmenter seg({{"", "left", "right"}});
  pipeline::RunOptions o;
  o.out_dir = fresh_dir("ok");
  o.segmenter_name = seg.name();
  std::size_t calls = 0;
  const auto sum = pipeline::run(src, seg, o, [&](std::size_t done, std::size_t total) {
    ++calls;
    EXPECT_EQ(total, 5u);
    EXPECT_LE(done, total);
  });
  EXPECT_EQ(sum.frames, 5u);
  EXPECT_EQ(calls, 5u);
  EXPECT_GT(sum.fps_compute, 0);
  EXPECT_GT(sum.fps_end_to_end, 0);
  for (int i = 0; i < 5; ++i) {
    const std::string id = "f" + std::to_string(i);
    const auto pts = io::read_ply(o.out_dir / (id + ".ply"));
    const auto inst = io::read_label_png16(o.out_dir / (id + "-instances.png"));
    std::ifstream js(o.out_dir / (id + ".json"));
    const auto j = nlohmann::json::parse(js);
    ASSERT_EQ(j["instances"].size(), 2u);
    std::size_t kept = 0;
    for (const auto& e : j["instances"]) kept += e["kept"].get<std::size_t>();
    EXPECT_EQ(kept, pts.size());
    EXPECT_EQ(j["instances"][0]["class_name"], "left");
    EXPECT_EQ(j["instances"][0]["w"], 50 * 60);
    for (const char* s : {"read", "segment", "vjtr", "bcc_drop", "write"}) EXPECT_TRUE(j["stage_ms"].contains(s)) << s;
    for (const auto& p : pts) {
      EXPECT_EQ(inst.at(p.u, p.v), p.instance);  // ids of the PLY match the instance image
      const float z = p.instance == 1 ? 0.8f : 0.7f;
      EXPECT_NEAR(p.p.z(), z, 1e-5);
      EXPECT_EQ(p.class_id, p.instance);
    }
  }
  std::ifstream ss(o.out_dir / "summary.json");
  const auto s = nlohmann::json::parse(ss);
  EXPECT_EQ(s["frames"], 5);
  EXPECT_TRUE(s["stage_ms"]["vjtr"].contains("median"));
  EXPECT_GT(s["fps_end_to_end"].get<double>(), 0);
}

TEST(Runner, AReadErrorStopsTheRunAndLeavesNoSummary) {
  FakeSource src(6, 3);
  segment::GroundTruthSegmenter seg{segment::GroundTruthParams{}};
  pipeline::RunOptions o;
  o.out_dir = fresh_dir("fail");
  try {
    (void)pipeline::run(src, seg, o);
    FAIL() << "expected an IoError";
  } catch (const io::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("fake/3-depth.png"), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(o.out_dir / "summary.json"));
  EXPECT_FALSE(fs::exists(o.out_dir / "f3.ply"));
  for (const auto& e : fs::directory_iterator(o.out_dir))  // no temp files left behind
    EXPECT_TRUE(e.path().extension() == ".ply" || e.path().extension() == ".png" ||
                e.path().extension() == ".json")
        << e.path();
}

TEST(Runner, MaxFramesAndNoOutputDir) {
  FakeSource src(10, 99);
  segment::GroundTruthSegmenter seg{segment::GroundTruthParams{}};
  pipeline::RunOptions o;
  o.max_frames = 3;
  const auto sum = pipeline::run(src, seg, o);
  EXPECT_EQ(sum.frames, 3u);
  o.recon.threads = 0;
  EXPECT_THROW((void)pipeline::run(src, seg, o), std::invalid_argument);
}

TEST(Runner, ExportsEachObjectAsPcd) {
  FakeSource src(2, 99);
  segment::GroundTruthSegmenter seg({{"", "left", "right"}});
  pipeline::RunOptions o;
  o.out_dir = fresh_dir("export");
  o.export_format = pipeline::parse_export_format("pcd");
  (void)pipeline::run(src, seg, o);
  const auto ply = io::read_ply(o.out_dir / "f1.ply");
  std::size_t left = 0;
  for (const auto& p : ply) left += p.instance == 1;
  const fs::path pcd = o.out_dir / "objects" / "f1-1-left.pcd";
  ASSERT_TRUE(fs::exists(pcd));
  std::ifstream in(pcd, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string tail = "DATA binary\n";
  const auto at = text.find(tail);
  ASSERT_NE(at, std::string::npos);
  EXPECT_NE(text.find("POINTS " + std::to_string(left) + "\n"), std::string::npos);
  EXPECT_EQ(text.size() - at - tail.size(), left * 24);
  EXPECT_TRUE(fs::exists(o.out_dir / "objects" / "f1-2-right.pcd"));
  EXPECT_THROW((void)pipeline::parse_export_format("las"), std::invalid_argument);
}

std::string file_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// The compute stage's per-object worker pool (ReconstructParams::threads) between the reader and
// the writer threads; run by the TSan suite (scripts/test-sanitizers tsan).
TEST(Runner, MoreComputeThreadsWriteTheSameFiles) {
  segment::GroundTruthSegmenter seg{segment::GroundTruthParams{}};
  pipeline::RunOptions one;
  one.out_dir = fresh_dir("threads1");
  one.queue_depth = 1;
  pipeline::RunOptions three = one;
  three.out_dir = fresh_dir("threads3");
  three.recon.threads = 3;
  FakeSource a(6, 99), b(6, 99);
  const auto sa = pipeline::run(a, seg, one);
  const auto sb = pipeline::run(b, seg, three);
  ASSERT_EQ(sa.frames, 6u);
  ASSERT_EQ(sb.frames, 6u);
  EXPECT_EQ(sa.points, sb.points);
  EXPECT_GT(sa.points, 0u);
  for (int i = 0; i < 6; ++i) {
    for (const std::string f : {".ply", "-instances.png"}) {
      const std::string name = "f" + std::to_string(i) + f;
      EXPECT_EQ(file_bytes(one.out_dir / name), file_bytes(three.out_dir / name)) << name;
    }
  }
}

// A writer that fails stops the reader and the compute stage, however full the queues are: the
// first frame's PLY path is taken by a folder, so the writer thread's first write throws.
TEST(Runner, AWriteErrorStopsEveryThreadAndIsRethrown) {
  FakeSource src(40, 99);
  segment::GroundTruthSegmenter seg{segment::GroundTruthParams{}};
  pipeline::RunOptions o;
  o.out_dir = fresh_dir("write_error");
  o.queue_depth = 1;
  fs::create_directories(o.out_dir / "f0.ply" / "taken");
  try {
    (void)pipeline::run(src, seg, o);
    FAIL() << "expected an IoError";
  } catch (const io::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("f0.ply"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(o.out_dir / "summary.json"));
}

TEST(Runner, MedianOfEvenAndOdd) {
  EXPECT_DOUBLE_EQ(pipeline::median({3, 1, 2}), 2);
  EXPECT_DOUBLE_EQ(pipeline::median({4, 1, 2, 3}), 2.5);
  EXPECT_DOUBLE_EQ(pipeline::median({}), 0);
}

}  // namespace
}  // namespace objrecon
