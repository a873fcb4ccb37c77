// run --resume: an interrupted folder is finished to the same files as an uninterrupted run
// (timings aside), only the incomplete frames are redone, and folders of other options or input are
// refused.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "objrecon/io/atomic_file.hpp"
#include "objrecon/pipeline/resume.hpp"
#include "objrecon/pipeline/runner.hpp"
#include "objrecon/segment/ground_truth.hpp"
#include "pipeline/fake_source.hpp"
#include "temp_dir.hpp"

namespace objrecon {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::FakeSource;

/// The ground-truth segmenter, counting the frames it is asked to segment.
class CountingSegmenter final : public segment::InstanceSegmenter {
 public:
  [[nodiscard]] std::vector<Instance> segment(const Frame& frame) const override {
    ++calls;
    return inner_.segment(frame);
  }
  [[nodiscard]] std::string name() const override { return inner_.name(); }
  mutable std::atomic<int> calls{0};

 private:
  segment::GroundTruthSegmenter inner_{segment::GroundTruthParams{{"", "left", "right"}}};
};

pipeline::RunOptions options(const fs::path& out) {
  pipeline::RunOptions o;
  o.out_dir = out;
  o.segmenter_name = "ground-truth";
  o.input_digest = "0123456789abcdef";
  o.recon.threads = 1;
  return o;
}

/// A file's bytes, or for the JSON outputs the document without its timing fields.
json comparable(const fs::path& p) {
  const std::string bytes = io::read_file_bytes(p);
  const std::string name = p.filename().string();
  if (p.extension() != ".json" || name == "run.json") return bytes;
  json j = json::parse(bytes);
  j.erase("stage_ms");
  if (name == "summary.json")
    for (const char* k : {"fps_compute", "fps_end_to_end", "wall_s"}) j.erase(k);
  return j;
}

void expect_same_folder(const fs::path& ref, const fs::path& got) {
  std::vector<std::string> a, b;
  for (const auto& e : fs::directory_iterator(ref)) a.push_back(e.path().filename().string());
  for (const auto& e : fs::directory_iterator(got)) b.push_back(e.path().filename().string());
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  ASSERT_EQ(a, b);
  for (const auto& n : a) EXPECT_EQ(comparable(ref / n), comparable(got / n)) << n;
}

TEST(Resume, FinishesAFailedRunToTheFilesOfAnUninterruptedOne) {
  testing::TempDir tmp;
  CountingSegmenter seg;
  {
    FakeSource src(5, 99);
    (void)pipeline::run(src, seg, options(tmp.path() / "ref"));
  }
  const fs::path out = tmp.path() / "out";
  FakeSource failing(5, 3);
  EXPECT_THROW((void)pipeline::run(failing, seg, options(out)), io::IoError);
  EXPECT_TRUE(fs::exists(out / "run.json"));
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  EXPECT_FALSE(fs::exists(out / "f3.json"));
  const auto f0_time = fs::last_write_time(out / "f0.ply");

  seg.calls = 0;
  auto o = options(out);
  o.resume = true;
  FakeSource src(5, 99);
  const auto sum = pipeline::run(src, seg, o);
  EXPECT_EQ(seg.calls, 2) << "only f3 and f4 are redone";
  EXPECT_EQ(sum.frames, 5u);
  EXPECT_EQ(fs::last_write_time(out / "f0.ply"), f0_time);
  expect_same_folder(tmp.path() / "ref", out);
  const json s = json::parse(io::read_file_bytes(out / "summary.json"));
  EXPECT_EQ(s.at("frames"), 5);
  EXPECT_GT(s.at("points").get<std::size_t>(), 0u);
}

TEST(Resume, RedoesTruncatedOrIncompleteFramesAndRemovesTemporaries) {
  testing::TempDir tmp;
  CountingSegmenter seg;
  const fs::path out = tmp.path() / "out";
  {
    FakeSource src(4, 99);
    (void)pipeline::run(src, seg, options(tmp.path() / "ref"));
    FakeSource again(4, 99);
    (void)pipeline::run(again, seg, options(out));
  }
  const std::string js = io::read_file_bytes(out / "f1.json");
  io::write_text_atomic(out / "f1.json",
                        js.substr(0, js.size() / 2));  // as a torn write would look
  fs::remove(out / "f2.ply");
  io::write_text_atomic(out / ".f3.ply.tmp.Ab12Cd", "half a file");
  fs::remove(out / "summary.json");

  EXPECT_FALSE(pipeline::completed_frame(out, "f1", pipeline::ExportFormat::None).has_value());
  EXPECT_FALSE(pipeline::completed_frame(out, "f2", pipeline::ExportFormat::None).has_value());
  const auto f0 = pipeline::completed_frame(out, "f0", pipeline::ExportFormat::None);
  ASSERT_TRUE(f0.has_value());
  EXPECT_EQ(f0->objects, 2u);
  EXPECT_FALSE(pipeline::completed_frame(out, "f0", pipeline::ExportFormat::Ply).has_value())
      << "exported objects are part of a frame";

  seg.calls = 0;
  auto o = options(out);
  o.resume = true;
  FakeSource src(4, 99);
  (void)pipeline::run(src, seg, o);
  EXPECT_EQ(seg.calls, 2);
  expect_same_folder(tmp.path() / "ref", out);  // the temporary is gone too
}

TEST(Resume, RefusesAFolderOfOtherOptionsOrInputOrNoManifest) {
  testing::TempDir tmp;
  CountingSegmenter seg;
  const fs::path out = tmp.path() / "out";
  {
    FakeSource src(2, 99);
    (void)pipeline::run(src, seg, options(out));
  }
  const std::string before = io::read_file_bytes(out / "f1.json");
  auto expect_refused = [&](pipeline::RunOptions o, const std::string& names) {
    o.resume = true;
    FakeSource src(2, 99);
    try {
      (void)pipeline::run(src, seg, o);
      ADD_FAILURE() << "resume accepted, expected a refusal naming " << names;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(names), std::string::npos) << e.what();
    }
  };
  auto o = options(out);
  o.recon.bcc.lambda = 3.0;
  expect_refused(o, "bcc_lambda is 2.5 there, 3.0 here");
  o = options(out);
  o.input_digest = "fedcba9876543210";
  expect_refused(o, "input_digest");
  o = options(out);
  o.max_frames = 1;
  expect_refused(o, "max_frames");
  EXPECT_EQ(io::read_file_bytes(out / "f1.json"), before);

  const fs::path foreign = tmp.path() / "foreign";
  fs::create_directories(foreign);
  io::write_text_atomic(foreign / "notes.txt", "mine\n");
  expect_refused(options(foreign), "no run.json");

  // An empty or missing folder is simply a fresh run.
  o = options(tmp.path() / "new");
  o.resume = true;
  FakeSource src(2, 99);
  EXPECT_EQ(pipeline::run(src, seg, o).frames, 2u);
}

TEST(Resume, APlainRunIntoAFinishedFolderRemovesItsSummaryFirst) {
  testing::TempDir tmp;
  CountingSegmenter seg;
  const fs::path out = tmp.path() / "out";
  FakeSource src(4, 99);
  (void)pipeline::run(src, seg, options(out));
  ASSERT_TRUE(fs::exists(out / "summary.json"));
  FakeSource failing(4, 1);
  EXPECT_THROW((void)pipeline::run(failing, seg, options(out)), io::IoError);
  EXPECT_FALSE(fs::exists(out / "summary.json"))
      << "a killed or failed rerun must not look finished";
}

TEST(Resume, InputDigestFollowsEveryByteAndName) {
  testing::TempDir tmp;
  const fs::path a = tmp.path() / "a";
  fs::create_directories(a / "sub");
  io::write_text_atomic(a / "x.txt", "hello");
  io::write_text_atomic(a / "sub" / "y.bin", std::string("\0\1\2", 3));
  const std::string d = pipeline::input_digest(a);
  EXPECT_EQ(d.size(), 16u);
  fs::copy(a, tmp.path() / "b", fs::copy_options::recursive);
  EXPECT_EQ(pipeline::input_digest(tmp.path() / "b"), d) << "a copy has the same digest";
  io::write_text_atomic(tmp.path() / "b" / "x.txt", "hellp");
  EXPECT_NE(pipeline::input_digest(tmp.path() / "b"), d);
  fs::rename(a / "x.txt", a / "z.txt");
  EXPECT_NE(pipeline::input_digest(a), d);
  EXPECT_THROW((void)pipeline::input_digest(tmp.path() / "missing"), io::IoError);
}

TEST(Resume, RemovesOnlyTheTemporariesOfTheAtomicWriter) {
  testing::TempDir tmp;
  for (const char* n :
       {".f1.ply.tmp.Xy12zW", ".run.json.tmp.000000", ".hidden", "f1.ply", "a.tmp.123456"})
    io::write_text_atomic(tmp.path() / n, "x");
  EXPECT_EQ(pipeline::remove_temp_files(tmp.path()), 2u);
  EXPECT_TRUE(fs::exists(tmp.path() / ".hidden"));
  EXPECT_TRUE(fs::exists(tmp.path() / "a.tmp.123456"));
  EXPECT_TRUE(fs::exists(tmp.path() / "f1.ply"));
  EXPECT_FALSE(pipeline::folder_empty(tmp.path()));
  EXPECT_TRUE(pipeline::folder_empty(tmp.path() / "missing"));
  EXPECT_EQ(pipeline::remove_temp_files(tmp.path() / "missing"), 0u);
}

}  // namespace
}  // namespace objrecon
