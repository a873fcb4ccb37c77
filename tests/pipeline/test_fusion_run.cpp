// run --fuse end to end on a synthetic kinect2 orbit (exact ground truth): camera tracked by
// ICP, ground-truth masks; then eval --fused's metrics, and the output formats.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "objrecon/eval/fused_eval.hpp"
#include "objrecon/io/atomic_file.hpp"
#include "objrecon/pipeline/fusion_run.hpp"
#include "objrecon/segment/ground_truth.hpp"
#include "objrecon/synth/generate.hpp"
#include "temp_dir.hpp"

namespace objrecon {
namespace {

/// A synthetic kinect2 orbit (4 objects, seed 3) written to tmp/scene, opened with its
/// ground-truth segmenter, and run options that write to tmp/out with fusion attached.
struct OrbitRun {
  io::SourceOptions so;
  std::unique_ptr<io::FrameSource> source;
  std::unique_ptr<segment::GroundTruthSegmenter> seg;
  pipeline::RunOptions ro;
  std::unique_ptr<pipeline::FusionRun> fusion;
};

OrbitRun orbit_run(const std::filesystem::path& tmp, int frames, double slide_m = 0, int slide_start = 0) {
  synth::SynthParams sp;
  sp.out_dir = tmp / "scene";
  sp.scene.objects = 4;
  sp.scene.frames = frames;
  sp.scene.seed = 3;
  sp.scene.motion = synth::Motion::Orbit;
  sp.scene.slide_m = slide_m;
  sp.scene.slide_start = slide_start;
  sp.threads = 2;
  (void)synth::generate(sp);
  OrbitRun r;
  r.so.path = sp.out_dir;
  r.source = io::open_source(r.so);
  segment::GroundTruthParams gp;
  gp.class_names = r.source->class_names();
  r.seg = std::make_unique<segment::GroundTruthSegmenter>(gp);
  r.ro.out_dir = tmp / "out";
  r.ro.segmenter_name = "ground-truth";
  r.ro.recon.threads = 2;
  r.fusion = std::make_unique<pipeline::FusionRun>(fusion::FusionParams{});
  r.fusion->attach(r.ro);
  return r;
}

TEST(FusionRun, SyntheticOrbitIsTrackedFusedAndKeepsItsIds) {
  testing::TempDir tmp;
  OrbitRun run = orbit_run(tmp.path(), 8);
  const io::SourceOptions& so = run.so;
  const segment::GroundTruthSegmenter& seg = *run.seg;
  const pipeline::RunOptions& ro = run.ro;
  const auto sum = pipeline::run(*run.source, seg, ro);
  ASSERT_EQ(sum.frames, 8u);
  EXPECT_GT(sum.fuse.median, 0.0);

  // Outputs: trajectory (world = first camera), objects.json, PLY layouts, object_id per instance.
  std::ifstream traj(ro.out_dir / "trajectory.txt");
  std::string line;
  std::getline(traj, line);
  EXPECT_EQ(line[0], '#');
  std::getline(traj, line);
  EXPECT_EQ(line, "0.000000 0.0000000 0.0000000 0.0000000 0.0000000 0.0000000 0.0000000 1.0000000");
  const auto poses = pipeline::read_tum_trajectory(ro.out_dir / "trajectory.txt");
  ASSERT_EQ(poses.size(), 8u);
  EXPECT_DOUBLE_EQ(poses[7].stamp, 7.0);
  const auto objs = nlohmann::json::parse(io::read_file_bytes(ro.out_dir / "objects.json"));
  ASSERT_EQ(objs["objects"].size(), 4u);
  for (const auto& o : objs["objects"]) {
    EXPECT_EQ(o["frames_seen"], 8);
    EXPECT_GT(o["points"].get<int>(), 500);
    const std::string ply = io::read_file_bytes(ro.out_dir / "objects" / (std::to_string(o["id"].get<int>()) + ".ply"));
    EXPECT_NE(ply.find("property uchar red\nproperty uchar green\nproperty uchar blue\nproperty float nx\nproperty float ny\n"
                       "property float nz\nproperty float confidence\nend_header\n"),
              std::string::npos);
    EXPECT_EQ(ply.size() - (ply.find("end_header\n") + 11), 31u * o["points"].get<std::size_t>());
    const std::string mesh = io::read_file_bytes(ro.out_dir / "objects" / (std::to_string(o["id"].get<int>()) + "-mesh.ply"));
    EXPECT_NE(mesh.find("element face " + std::to_string(o["mesh_faces"].get<int>())), std::string::npos);
  }
  const auto fj = nlohmann::json::parse(io::read_file_bytes(ro.out_dir / "000003.json"));
  for (const auto& i : fj["instances"]) EXPECT_GE(i["object_id"].get<int>(), 1);
  EXPECT_TRUE(std::filesystem::exists(ro.out_dir / "summary.json"));

  // The metrics (targets: ATE <= 5 mm, accuracy <= 1.5 mm, completeness >= 90 %, one id).
  const auto rep = eval::evaluate_fused(so, ro.out_dir);
  EXPECT_EQ(rep.frames, 8u);
  EXPECT_LT(rep.ate_rmse_m, 2e-3);
  ASSERT_EQ(rep.objects.size(), 4u);
  for (const auto& o : rep.objects) {
    EXPECT_EQ(o.ids.size(), 1u) << o.class_name;
    EXPECT_EQ(o.switches, 0u) << o.class_name;
    EXPECT_LT(o.mean_mm, 1.5) << o.class_name;
    EXPECT_GT(o.completeness, 0.9) << o.class_name;
  }
  // The ground-truth trajectory written by eval, fed back as known poses: ATE ~ 0.
  io::write_text_atomic(tmp / "gt.txt", rep.gt_trajectory_tum);
  auto source2 = io::open_source(so);
  pipeline::RunOptions ro2 = ro;
  ro2.out_dir = tmp / "out-poses";
  pipeline::FusionRun known(fusion::FusionParams{}, pipeline::read_tum_trajectory(tmp / "gt.txt"));
  known.attach(ro2);
  (void)pipeline::run(*source2, seg, ro2);
  EXPECT_LT(eval::evaluate_fused(so, ro2.out_dir).ate_rmse_m, 1e-5);
}

TEST(FusionRun, SlidingObjectHasItsOwnTrackAndAStaticObjectsAccuracy) {
  // Synthetic kinect2 orbit in which one object slides 6 cm along the table (and turns 15
  // degrees) from frame 3 on; camera tracked by ICP on the static surfaces, ground-truth masks.
  testing::TempDir tmp;
  OrbitRun run = orbit_run(tmp.path(), 12, 0.06, 3);
  const io::SourceOptions& so = run.so;
  const pipeline::RunOptions& ro = run.ro;
  (void)pipeline::run(*run.source, *run.seg, ro);
  const auto objs = nlohmann::json::parse(io::read_file_bytes(ro.out_dir / "objects.json"));
  ASSERT_EQ(objs["objects"].size(), 4u);

  const auto rep = eval::evaluate_fused(so, ro.out_dir);
  EXPECT_LT(rep.ate_rmse_m, 3e-3);  // the slider does not drag the camera
  ASSERT_EQ(rep.objects.size(), 4u);
  int moved = 0;
  double static_acc = 0, moved_acc = 0;
  for (const auto& o : rep.objects) {
    EXPECT_EQ(o.ids.size(), 1u) << o.class_name;
    EXPECT_EQ(o.switches, 0u) << o.class_name;
    EXPECT_EQ(o.fused_moving, o.moved) << o.class_name;  // the slider is moving, no static one is
    if (o.moved) {
      ++moved;
      moved_acc = o.mean_mm;
      EXPECT_EQ(o.track_frames, 10u);  // the first two frames off its static pose wait for confirmation
      EXPECT_LT(o.track_mean_mm, 2.0) << o.class_name;  // tolerance: 2 mm mean, 4 mm worst frame
      EXPECT_LT(o.track_max_mm, 4.0) << o.class_name;
      EXPECT_GT(o.completeness, 0.85) << o.class_name;
    } else {
      static_acc = std::max(static_acc, o.mean_mm);
    }
  }
  EXPECT_EQ(moved, 1);
  // As accurate as a static object: within 1.5x of the worst static one.
  EXPECT_LT(moved_acc, 1.5 * static_acc) << "moving " << moved_acc << " mm, static up to " << static_acc << " mm";
  EXPECT_LT(moved_acc, 1.5);
  // objects.json: the slider's poses, one per frame, TUM order (tx ty tz qx qy qz qw).
  int with_poses = 0;
  for (const auto& o : objs["objects"]) {
    if (!o["moving"].get<bool>()) {
      EXPECT_FALSE(o.contains("poses"));
      continue;
    }
    ++with_poses;
    ASSERT_EQ(o["poses"].size(), 10u);
    EXPECT_EQ(o["frames_seen"], 12);
    EXPECT_EQ(o["poses"][0]["T"], (std::vector<double>{0, 0, 0, 0, 0, 0, 1}));
    EXPECT_DOUBLE_EQ(o["poses"][9]["stamp"].get<double>(), 11.0);
  }
  EXPECT_EQ(with_poses, 1);
}

TEST(FusionRun, TumTrajectoryRoundTripAndErrors) {
  testing::TempDir tmp;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
  io::write_text_atomic(tmp / "t.txt", "# comment\n" + pipeline::tum_line(1305031102.175304, T));
  const auto p = pipeline::read_tum_trajectory(tmp / "t.txt");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NEAR(p[0].stamp, 1305031102.175304, 1e-6);
  EXPECT_TRUE(p[0].T.isApprox(T, 1e-6));
  io::write_text_atomic(tmp / "bad.txt", "1 2 3\n");
  try {
    (void)pipeline::read_tum_trajectory(tmp / "bad.txt");
    FAIL() << "no error";
  } catch (const io::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.txt:1"), std::string::npos);
  }
  Frame f;
  f.id = "1305031102.175304";
  f.index = 4;
  EXPECT_NEAR(pipeline::frame_stamp(f), 1305031102.175304, 1e-6);
  f.id = "000004";
  EXPECT_EQ(pipeline::frame_stamp(f), 4.0);
}

}  // namespace
}  // namespace objrecon
