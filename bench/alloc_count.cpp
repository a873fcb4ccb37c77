// Heap allocations per frame of the compute stages (geometric segmenter -> VJTR -> BCC-Drop) on
// real YCB-Video frames, after warm-up. Replaces the global operator new/delete with counting
// versions; the counts are exact (every allocation through operator new, on any thread).
//
//   alloc_count [--scene DIR] [--frames N] [--warmup N] [--threads T] [--max-per-frame N]
//
// Loads the frames first, runs every frame `warmup` times uncounted, then once counted, and
// prints per stage the median and maximum allocations per frame, the bytes, and the large
// allocations (>= 128 KiB: glibc maps those afresh, so each costs page faults on first touch).
// With --max-per-frame N it exits 1 when the median of the whole compute step exceeds N.
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <string>
#include <vector>

#include "objrecon/core/reconstruct.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/segment/geometric.hpp"

namespace {

std::atomic<std::size_t> g_count{0}, g_bytes{0}, g_large{0};
constexpr std::size_t kLarge = 128 * 1024;

void* counted(std::size_t n, std::size_t align) {
  g_count.fetch_add(1, std::memory_order_relaxed);
  g_bytes.fetch_add(n, std::memory_order_relaxed);
  if (n >= kLarge) g_large.fetch_add(1, std::memory_order_relaxed);
  if (n == 0) n = 1;
  void* p = nullptr;
  if (align <= alignof(std::max_align_t)) {
    p = std::malloc(n);
  } else if (posix_memalign(&p, align, n) != 0) {
    p = nullptr;
  }
  return p;
}

struct Tally {
  std::size_t count, bytes, large;
};

Tally now() { return {g_count.load(), g_bytes.load(), g_large.load()}; }
Tally since(const Tally& t0) {
  const Tally t = now();
  return {t.count - t0.count, t.bytes - t0.bytes, t.large - t0.large};
}

}  // namespace

void* operator new(std::size_t n) {
  void* p = counted(n, 0);
  if (!p) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted(n, 0); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted(n, 0); }
void* operator new(std::size_t n, std::align_val_t a) {
  void* p = counted(n, static_cast<std::size_t>(a));
  if (!p) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace {

std::size_t median(std::vector<std::size_t> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

void report(const char* stage, const std::vector<Tally>& t) {
  std::vector<std::size_t> c, b, l;
  for (const Tally& x : t) {
    c.push_back(x.count);
    b.push_back(x.bytes);
    l.push_back(x.large);
  }
  auto mx = [](const std::vector<std::size_t>& v) {
    return v.empty() ? 0 : *std::max_element(v.begin(), v.end());
  };
  std::printf("%-10s %10zu %10zu %14.1f %10zu %10zu\n", stage, median(c), mx(c),
              static_cast<double>(median(b)) / 1024.0, median(l), mx(l));
}

int usage() {
  std::fprintf(stderr,
               "usage: alloc_count [--scene DIR] [--frames N] [--warmup N] [--threads T] "
               "[--max-per-frame N]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path scene = std::filesystem::path(OBJRECON_DATA_DIR) / "ycbv" / "0001";
  std::size_t frames = 20, warmup = 2;
  int threads = 2;
  long max_per_frame = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return usage();
    const char* v = argv[++i];
    if (a == "--scene")
      scene = v;
    else if (a == "--frames")
      frames = std::strtoul(v, nullptr, 10);
    else if (a == "--warmup")
      warmup = std::strtoul(v, nullptr, 10);
    else if (a == "--threads")
      threads = std::atoi(v);
    else if (a == "--max-per-frame")
      max_per_frame = std::atol(v);
    else
      return usage();
  }
  if (!std::filesystem::exists(scene)) {
    std::fprintf(stderr, "error: %s: no such scene (shared data missing)\n",
                 scene.string().c_str());
    return 1;
  }
  try {
    objrecon::io::SourceOptions so;
    so.path = scene;
    auto src = objrecon::io::open_source(so);
    std::vector<objrecon::Frame> fs;
    while (fs.size() < frames) {
      auto f = src->next();
      if (!f) break;
      fs.push_back(std::move(*f));
    }
    objrecon::segment::GeometricParams gp;
    gp.threads = threads;
    const objrecon::segment::GeometricSegmenter seg(gp);
    objrecon::ReconstructParams rp;
    rp.threads = threads;
    rp.validate();
    std::unique_ptr<objrecon::segment::SegmenterWorkspace> ws = seg.make_workspace();
    std::vector<objrecon::Instance> inst;
    std::vector<Tally> t_seg, t_rec, t_all;
    for (std::size_t pass = 0; pass <= warmup; ++pass) {
      const bool count = pass == warmup;
      for (const objrecon::Frame& f : fs) {
        const Tally t0 = now();
        seg.segment_into(f, ws.get(), inst);
        const Tally t1 = now();
        objrecon::FrameReconstruction rec = objrecon::reconstruct(f, inst, rp);
        const Tally s1 = since(t1), s0 = since(t0);
        if (!count) continue;
        t_seg.push_back({t1.count - t0.count, t1.bytes - t0.bytes, t1.large - t0.large});
        t_rec.push_back(s1);
        t_all.push_back(s0);
      }
    }
    std::printf("%s, %zu frames, %d threads, after %zu warm-up passes\n", scene.string().c_str(),
                fs.size(), threads, warmup);
    std::printf("%-10s %10s %10s %14s %10s %10s\n", "stage", "allocs", "max", "KiB", ">=128KiB",
                "max");
    report("segment", t_seg);
    report("vjtr+bcc", t_rec);
    report("compute", t_all);
    if (max_per_frame >= 0) {
      std::vector<std::size_t> c;
      for (const Tally& x : t_all) c.push_back(x.count);
      if (median(c) > static_cast<std::size_t>(max_per_frame)) {
        std::fprintf(stderr, "error: %zu allocations per frame (median) > %ld\n", median(c),
                     max_per_frame);
        return 1;
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
