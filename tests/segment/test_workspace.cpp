// GeometricSegmenter::segment_into with a reused workspace: the same instances as segment()
// (the oracle) on real and synthetic frames of two sizes in any order, and steady-state frames
// that allocate (almost) nothing. This binary replaces the global operator new to count.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "objrecon/io/frame_source.hpp"
#include "objrecon/segment/geometric.hpp"
#include "segment/synthetic_scene.hpp"
#include "test_data.hpp"

namespace {
std::atomic<std::size_t> g_allocs{0}, g_large{0};
constexpr std::size_t kLarge = 128 * 1024;  // glibc maps blocks this large afresh by default
}  // namespace

void* operator new(std::size_t n) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  if (n >= kLarge) g_large.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace objrecon::segment {
namespace {

std::vector<Frame> ycbv_frames(std::size_t n) {
  io::SourceOptions opt;
  opt.path = objrecon::testing::data_dir() / "ycbv" / "0001";
  auto src = io::open_source(opt);
  std::vector<Frame> out;
  while (out.size() < n) {
    auto f = src->next();
    if (!f) break;
    out.push_back(std::move(*f));
  }
  return out;
}

Frame small_synthetic_frame() {
  objrecon::testing::SynthScene s;
  s.width = 320;
  s.height = 240;
  s.K = {285.0, 285.0, 159.5, 119.5, 0.0};
  s.boxes.push_back({{-0.12, -0.05, 0.0}, {0.0, 0.07, 0.12}, {180, 150, 60}});
  s.boxes.push_back({{0.05, -0.02, 0.0}, {0.15, 0.10, 0.06}, {40, 90, 200}});
  return objrecon::testing::render(s);
}

void expect_same(const std::vector<Instance>& a, const std::vector<Instance>& b,
                 const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].mask.width, b[k].mask.width) << what;
    EXPECT_EQ(a[k].mask.height, b[k].mask.height) << what;
    EXPECT_TRUE(a[k].mask.data == b[k].mask.data) << what << ": mask " << k;
    EXPECT_EQ(a[k].score, b[k].score) << what;
    EXPECT_EQ(a[k].box.u0, b[k].box.u0) << what;
    EXPECT_EQ(a[k].box.v1, b[k].box.v1) << what;
    EXPECT_EQ(a[k].class_name, b[k].class_name) << what;
  }
}

TEST(GeometricWorkspace, SegmentIntoEqualsSegmentAcrossFramesAndSizes) {
  OBJRECON_REQUIRE_DATA("ycbv/0001");
  const std::vector<Frame> real = ycbv_frames(4);
  ASSERT_EQ(real.size(), 4u);
  const Frame small = small_synthetic_frame();
  GeometricParams p;
  p.threads = 2;
  const GeometricSegmenter seg(p);
  const auto ws = seg.make_workspace();
  ASSERT_NE(ws, nullptr);
  std::vector<Instance> out;
  // Real frames, a smaller synthetic one in between, then the real ones again (backwards).
  const std::vector<const Frame*> order = {&real[0], &real[1], &small,   &real[2],
                                           &real[3], &small,   &real[1], &real[0]};
  for (std::size_t k = 0; k < order.size(); ++k) {
    seg.segment_into(*order[k], ws.get(), out);
    expect_same(out, seg.segment(*order[k]),
                "call " + std::to_string(k) + " (" + order[k]->source + ")");
  }
  EXPECT_GE(seg.segment(small).size(), 2u);  // the synthetic frame is not trivially empty
}

TEST(GeometricWorkspace, SteadyStateFramesAllocateAlmostNothing) {
  OBJRECON_REQUIRE_DATA("ycbv/0001");
  const std::vector<Frame> frames = ycbv_frames(5);
  ASSERT_EQ(frames.size(), 5u);
  const GeometricSegmenter seg;  // one thread: no thread start-ups counted
  const auto ws = seg.make_workspace();
  std::vector<Instance> out;
  for (int pass = 0; pass < 2; ++pass) {
    for (const Frame& f : frames) seg.segment_into(f, ws.get(), out);
  }
  std::size_t worst = 0, large = 0, without = 0;
  for (const Frame& f : frames) {
    const std::size_t a0 = g_allocs.load(), l0 = g_large.load();
    seg.segment_into(f, ws.get(), out);
    worst = std::max(worst, g_allocs.load() - a0);
    large += g_large.load() - l0;
  }
  {
    const std::size_t a0 = g_allocs.load();
    (void)seg.segment(frames[0]);
    without = g_allocs.load() - a0;
  }
  // The remainder: the supports' own inlier masks and hulls, a few per-component boxes.
  EXPECT_LE(worst, 64u) << "allocations in one steady-state frame";
  EXPECT_EQ(large, 0u) << "allocations of >= 128 KiB in steady-state frames";
  EXPECT_GT(without, 10 * std::max<std::size_t>(worst, 1))
      << "segment() without a workspace (control)";
}

TEST(GeometricWorkspace, ForeignWorkspaceThrows) {
  struct Other : SegmenterWorkspace {};
  Other other;
  std::vector<Instance> out;
  const Frame f = small_synthetic_frame();
  EXPECT_THROW(GeometricSegmenter().segment_into(f, &other, out), std::invalid_argument);
  GeometricSegmenter().segment_into(f, nullptr, out);  // null: a workspace of its own
  EXPECT_GE(out.size(), 2u);
}

}  // namespace
}  // namespace objrecon::segment
