// `objrecon synth` command layer: exit codes and the one-line error message.
#include <gtest/gtest.h>

#include "cmd_synth.hpp"
#include "objrecon/io/frame_source.hpp"
#include "synth/synth_fixtures.hpp"
#include "test_data.hpp"

using objrecon::app::run_synth_command;
using objrecon::app::SynthCliOptions;
using objrecon::testing::TempDir;

TEST(SynthCli, WritesARecordingAndReportsErrorsOnOneLine) {
  TempDir tmp;
  SynthCliOptions o;
  o.out = (tmp.path() / "scene").string();
  o.objects = 3;
  o.frames = 2;
  o.sensor = "xtion";
  o.motion = "orbit";
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(run_synth_command(o), 0);
  const std::string log = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(log.find("wrote 2 frames with 3 objects"), std::string::npos) << log;
  objrecon::io::SourceOptions so;
  so.path = o.out;
  EXPECT_EQ(objrecon::io::open_source(so)->size(), std::optional<std::size_t>(2));

  for (const auto& bad : {std::pair<std::string, std::string>{"sensor", "unknown sensor 'kinect3'"},
                          {"motion", "unknown motion 'spin'"},
                          {"objects", "objects must be in 1..50"}}) {
    SynthCliOptions b = o;
    if (bad.first == "sensor") b.sensor = "kinect3";
    if (bad.first == "motion") b.motion = "spin";
    if (bad.first == "objects") b.objects = 0;
    ::testing::internal::CaptureStderr();
    EXPECT_EQ(run_synth_command(b), 1);
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(err.rfind("error: ", 0), 0u) << err;
    EXPECT_NE(err.find(bad.second), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  }
}

TEST(SynthCli, YcbTrainLayoutNeedsItsModelsFolderAndWritesEveryClass) {
  TempDir tmp;
  SynthCliOptions o;
  o.out = (tmp.path() / "train").string();
  o.layout = "ycb-train";
  o.frames = 1;
  for (const auto& bad : {std::pair<std::string, std::string>{"", "models_dir"},
                          {"/nonexistent/models-textured", "textured models folder does not exist"},
                          {"layout", "unknown layout 'grid'"}}) {
    SynthCliOptions b = o;
    b.models_textured = bad.first;
    if (bad.first == "layout") b.layout = "grid";
    ::testing::internal::CaptureStderr();
    EXPECT_EQ(run_synth_command(b), 1);
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(err.rfind("error: ", 0), 0u) << err;
    EXPECT_NE(err.find(bad.second), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  }
  OBJRECON_REQUIRE_DATA("ycbv/models-textured");
  o.models_textured = (objrecon::testing::data_dir() / "ycbv/models-textured").string();
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(run_synth_command(o), 0);
  const std::string log = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(log.find("wrote 1 frames with 21 classes"), std::string::npos) << log;
  objrecon::io::SourceOptions so;
  so.path = o.out;
  EXPECT_EQ(objrecon::io::open_source(so)->size(), std::optional<std::size_t>(1));
}
