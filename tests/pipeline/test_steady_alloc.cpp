// Steady-state frames of pipeline::run allocate no large heap blocks: the frames' images, the
// decoders' and encoders' buffers, the instance images and the point buffers go round in pools
// (runner.cpp), so the heap's high-water mark is reached in the first frames (scripts/soak measures
// the resident memory of 10,000 frames; this test counts the allocations themselves).
//
// This executable replaces the global operator new (C++ allocations only; zlib's and
// libdeflate's own malloc calls are not seen) and counts, between two frames written after the
// warm-up, the calls and the calls of at least kLarge bytes.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <execinfo.h>
#include <unistd.h>

#include "objrecon/io/frame_source.hpp"
#include "objrecon/io/repeat_source.hpp"
#include "objrecon/pipeline/runner.hpp"
#include "objrecon/segment/geometric.hpp"
#include "objrecon/synth/frame.hpp"
#include "objrecon/synth/generate.hpp"
#include "temp_dir.hpp"

namespace {

constexpr std::size_t kLarge = 64 * 1024;  // a 640x480 image is 0.3-1.2 MB, its rows 1-4 kB
constexpr std::size_t kImage = 512 * 1024;  // image-sized: a 640x480 frame's depth, colour, labels
// What is left of >= kLarge (1.8 a frame measured): the geometric segmenter's support search
// (src/segment/supports.cpp, a 320x240 mask, 2 a frame); not pooled yet.
constexpr double kMaxLargePerFrame = 3.0;

std::atomic<bool> g_counting{false};
std::atomic<std::size_t> g_calls{0}, g_large{0}, g_image{0};

void* counted(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) {
    g_calls.fetch_add(1, std::memory_order_relaxed);
    if (n >= kLarge) {
      g_large.fetch_add(1, std::memory_order_relaxed);
      if (n >= kImage) g_image.fetch_add(1, std::memory_order_relaxed);
      if (std::getenv("STEADY_TRACE")) {
        void* bt[12];
        const int k = backtrace(bt, 12);
        char line[64];
        const int len = std::snprintf(line, sizeof line, "LARGE %zu\n", n);
        (void)!write(2, line, static_cast<std::size_t>(len));
        backtrace_symbols_fd(bt, k, 2);
      }
    }
  }
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}

}  // namespace

void* operator new(std::size_t n) { return counted(n); }
void* operator new[](std::size_t n) { return counted(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return counted(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace objrecon {
namespace {

TEST(SteadyAlloc, RunsFramesWithoutLargeHeapAllocationsAfterWarmUp) {
  testing::TempDir tmp;
  // The soak's recording (scripts/soak): 10 frames, 640x480, 4 objects, seed 7, orbit.
  synth::SynthParams sp;
  sp.out_dir = tmp.path() / "scene";
  sp.scene.objects = 4;
  sp.scene.frames = 10;
  sp.scene.seed = 7;
  sp.scene.motion = synth::Motion::Orbit;
  sp.sensor.kind = synth::parse_sensor("xtion");
  sp.threads = 2;
  (void)synth::generate(sp);

  io::SourceOptions so;
  so.path = sp.out_dir;
  so.read_labels = false;  // as objrecon run reads it for the geometric segmenter
  auto source = io::repeat_source(io::open_source(so), 6);
  segment::GeometricParams gp;
  gp.threads = 2;
  const segment::GeometricSegmenter seg(gp);
  pipeline::RunOptions ro;
  ro.out_dir = tmp.path() / "out";
  ro.segmenter_name = "geometric";
  ro.recon.threads = 2;

  constexpr std::size_t kFrom = 30, kTo = 50;  // frames written: warm-up = 3 passes
  std::size_t calls = 0, large = 0, image = 0;
  const pipeline::RunSummary sum = pipeline::run(*source, seg, ro, [&](std::size_t done, std::size_t) {
    if (done == kFrom) {
      g_calls = 0;
      g_large = 0;
      g_image = 0;
      g_counting = true;
    } else if (done == kTo) {
      g_counting = false;
      calls = g_calls;
      large = g_large;
      image = g_image;
    }
  });
  g_counting = false;
  ASSERT_EQ(sum.frames, 60u);
  const double frames = static_cast<double>(kTo - kFrom);
  RecordProperty("allocations_per_frame", std::to_string(static_cast<double>(calls) / frames));
  RecordProperty("large_allocations_per_frame", std::to_string(static_cast<double>(large) / frames));
  std::printf("steady state: %.1f allocations per frame, %.2f of >= %zu bytes, %zu of >= %zu bytes in %zu frames\n",
              static_cast<double>(calls) / frames, static_cast<double>(large) / frames, kLarge, image, kImage,
              kTo - kFrom);
  EXPECT_GT(calls, 0u);  // the counter sees the run (small allocations are not pooled yet)
  // Before the pools, 7 image-sized blocks a frame: the decoded colour and depth and their
  // filtered rows, the float depth, the instance image and the PNG encoder's rows.
  EXPECT_EQ(image, 0u);
  EXPECT_LE(static_cast<double>(large) / frames, kMaxLargePerFrame);
}

}  // namespace
}  // namespace objrecon
