// Batch sharding, completeness and merging (the end-to-end shard run is tests/package/shards.sh).
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "objrecon/io/atomic_file.hpp"
#include "objrecon/pipeline/batch.hpp"
#include "objrecon/pipeline/batch_merge.hpp"
#include "temp_dir.hpp"

namespace objrecon {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using pipeline::Sequence;
using pipeline::Shard;

std::vector<Sequence> make_list(std::size_t n) {
  std::vector<Sequence> out;
  for (std::size_t i = 0; i < n; ++i)
    out.push_back({"s" + std::to_string(i), "data/s" + std::to_string(i), {}});
  return out;
}

/// summary.json as run_batch leaves it for `seq` under `run`.
json complete_summary(const Sequence& seq, const pipeline::RunOptions& run, std::size_t frames) {
  return json{{"frames", frames},
              {"source", seq.spec},
              {"points", 100 * frames},
              {"dropped", 1},
              {"objects", 3 * frames},
              {"wall_s", 0.5},
              {"fps_end_to_end", 40.0},
              {"stage_ms", {{"compute", {{"mean", 20.0}, {"median", 19.0}}}}},
              {"parameters", json::parse(pipeline::parameters_json(run))},
              {"batch",
               {{"name", seq.name},
                {"spec", seq.spec},
                {"max_frames", run.max_frames},
                {"cpu_s", 1.0},
                {"digest", "0123456789abcdef"}}}};
}

void write_json(const fs::path& p, const json& j) {
  fs::create_directories(p.parent_path());
  io::write_text_atomic(p, j.dump());
}

/// A manifest as run_batch writes it, every owned sequence "done".
json manifest(const std::vector<Sequence>& list, const Shard& shard) {
  json names = json::array(), seqs = json::array();
  for (const auto& s : list) names.push_back(s.name);
  for (const auto p : pipeline::shard_positions(list.size(), shard)) {
    seqs.push_back({{"name", list[p].name}, {"position", p}, {"status", "done"}, {"error", ""}});
  }
  char digest[17];
  std::snprintf(digest, sizeof digest, "%016llx",
                static_cast<unsigned long long>(pipeline::list_digest(list)));
  return json{{"shard", shard.index},  {"count", shard.count}, {"list_size", list.size()},
              {"list_digest", digest}, {"list", names},        {"threads", 1},
              {"wall_s", 2.0},         {"sequences", seqs}};
}

TEST(Batch, ShardsPartitionTheList) {
  for (std::size_t total = 0; total <= 23; ++total) {
    for (std::size_t count = 1; count <= 6; ++count) {
      std::vector<int> owner(total, -1);
      for (std::size_t i = 0; i < count; ++i) {
        const auto mine = pipeline::shard_positions(total, Shard{i, count});
        EXPECT_TRUE(std::is_sorted(mine.begin(), mine.end()));
        // Balanced: sizes differ by at most one.
        EXPECT_LE(mine.size(), total / count + 1);
        EXPECT_GE(mine.size(), total / count);
        for (const auto p : mine) {
          ASSERT_LT(p, total);
          EXPECT_EQ(owner[p], -1) << "position " << p << " in two shards of " << count;
          owner[p] = static_cast<int>(i);
        }
      }
      for (std::size_t p = 0; p < total; ++p) EXPECT_EQ(owner[p], static_cast<int>(p % count));
    }
  }
}

TEST(Batch, BadShardsAndListsThrow) {
  EXPECT_THROW(Shard({3, 3}).validate(), std::invalid_argument);
  EXPECT_THROW(Shard({0, 0}).validate(), std::invalid_argument);
  EXPECT_NO_THROW(Shard({2, 3}).validate());
  auto list = make_list(3);
  EXPECT_NO_THROW(pipeline::check_sequence_list(list, "list.txt"));
  list[2].name = "s0";
  EXPECT_THROW(pipeline::check_sequence_list(list, "list.txt"), std::invalid_argument);
  list[2].name = "../x";
  EXPECT_THROW(pipeline::check_sequence_list(list, "list.txt"), std::invalid_argument);
  EXPECT_THROW(pipeline::check_sequence_list({}, "list.txt"), std::invalid_argument);
  EXPECT_NE(pipeline::list_digest(make_list(3)), pipeline::list_digest(make_list(4)));
}

TEST(Batch, CompleteOnlyWithAMatchingBatchSummary) {
  testing::TempDir tmp;
  const Sequence seq{"s0", "data/s0 --format ycbv", {}};
  pipeline::RunOptions run;
  run.segmenter_name = "geometric";
  run.max_frames = 5;
  const auto dir = tmp.path() / "s0";
  EXPECT_FALSE(pipeline::is_complete(dir, seq, run));  // no folder
  fs::create_directories(dir);
  io::write_text_atomic(dir / "summary.json", "{\"frames\": 3");  // truncated
  EXPECT_FALSE(pipeline::is_complete(dir, seq, run));
  json j = complete_summary(seq, run, 3);
  write_json(dir / "summary.json", j);
  EXPECT_TRUE(pipeline::is_complete(dir, seq, run));
  pipeline::RunOptions more_threads = run;
  more_threads.recon.threads = run.recon.threads + 3;
  EXPECT_TRUE(pipeline::is_complete(dir, seq, more_threads)) << "threads do not change the results";
  pipeline::RunOptions other = run;
  other.max_frames = 6;
  EXPECT_FALSE(pipeline::is_complete(dir, seq, other));
  other = run;
  other.recon.bcc.lambda = run.recon.bcc.lambda + 1;
  EXPECT_FALSE(pipeline::is_complete(dir, seq, other));
  other = run;
  other.segmenter_name = "ground-truth";
  EXPECT_FALSE(pipeline::is_complete(dir, seq, other));
  EXPECT_FALSE(pipeline::is_complete(dir, Sequence{"s0", "data/s0", {}}, run));
  j.erase("batch");  // as pipeline::run leaves it before the batch block is added
  write_json(dir / "summary.json", j);
  EXPECT_FALSE(pipeline::is_complete(dir, seq, run));
}

TEST(Batch, MergeChecksEveryShardAndSequence) {
  testing::TempDir tmp;
  const auto root = tmp.path();
  const auto list = make_list(5);
  pipeline::RunOptions run;
  for (std::size_t i = 0; i < list.size(); ++i)
    write_json(root / list[i].name / "summary.json", complete_summary(list[i], run, i + 1));
  write_json(pipeline::manifest_path(root, {0, 2}), manifest(list, {0, 2}));
  // Shard 1 has not finished.
  try {
    (void)pipeline::merge_batch(root);
    FAIL() << "merged without shard 1";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("shard 1 of 2 has not finished"), std::string::npos)
        << e.what();
  }
  write_json(pipeline::manifest_path(root, {1, 2}), manifest(list, {1, 2}));
  const auto r = pipeline::merge_batch(root);
  ASSERT_EQ(r.sequences.size(), 5u);
  EXPECT_EQ(r.frames, 1u + 2 + 3 + 4 + 5);
  EXPECT_EQ(r.objects, 3u * 15);
  EXPECT_DOUBLE_EQ(r.frames_per_core_second(), 15.0 / 5.0);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(r.sequences[i].name, list[i].name);
    EXPECT_EQ(r.sequences[i].shard, i % 2);
  }
  EXPECT_NE(r.to_markdown().find("5 sequences in 2 shards"), std::string::npos);
  EXPECT_EQ(json::parse(r.to_json()).at("frames").get<int>(), 15);

  // A sequence claimed by both shards, an incomplete one, and a manifest of another shard count.
  json m1 = manifest(list, {1, 2});
  m1["sequences"].push_back({{"name", "s0"}, {"position", 0}, {"status", "done"}});
  write_json(pipeline::manifest_path(root, {1, 2}), m1);
  fs::remove(root / "s3" / "summary.json");
  write_json(pipeline::manifest_path(root, {0, 3}), manifest(list, {0, 3}));
  try {
    (void)pipeline::merge_batch(root);
    FAIL() << "merged a broken batch";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'s0' done twice"), std::string::npos) << msg;
    EXPECT_NE(msg.find("s3/summary.json: missing"), std::string::npos) << msg;
    EXPECT_NE(msg.find("a shard of 3"), std::string::npos) << msg;
  }
}

TEST(Batch, MergeWithoutManifestsNamesTheRoot) {
  testing::TempDir tmp;
  try {
    (void)pipeline::merge_batch(tmp.path());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no shard manifests"), std::string::npos);
  }
}

}  // namespace
}  // namespace objrecon
