// Cost of refusing oversized inputs in-process (io::InputLimits), against reading a real frame:
// a PNG whose IHDR claims 20000x20000, a PLY header of 10^9 vertices, a meta.mat variable of
// 100000x100000 doubles, a 300 MB (sparse) OBJ. Counter rss_growth_kB: the process's peak RSS
// after the benchmark minus before it.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "objrecon/io/cloud_io.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/io/image_io.hpp"
#include "objrecon/io/mesh_io.hpp"
#include "objrecon/io/ycbv_meta.hpp"

namespace {

namespace fs = std::filesystem;
using namespace objrecon;

std::string le32(std::uint32_t x) {
  return {static_cast<char>(x), static_cast<char>(x >> 8), static_cast<char>(x >> 16),
          static_cast<char>(x >> 24)};
}
std::string be32(std::uint32_t x) {
  return {static_cast<char>(x >> 24), static_cast<char>(x >> 16), static_cast<char>(x >> 8),
          static_cast<char>(x)};
}

const fs::path& dir() {
  // Never destroyed, so that the exit handler below may still use it.
  static const fs::path& d = *new fs::path([] {
    const fs::path p =
        fs::temp_directory_path() / ("objrecon-bench-limits-" + std::to_string(::getpid()));
    fs::create_directories(p);
    auto put = [&](const char* name, const std::string& bytes) {
      std::ofstream(p / name, std::ios::binary) << bytes;
    };
    std::string png("\x89PNG\r\n\x1a\n", 8);
    png +=
        be32(13) + "IHDR" + be32(20000) + be32(20000) + std::string("\x08\x02\0\0\0", 5) + be32(0);
    put("huge.png", png + be32(0) + "IEND" + be32(0xAE426082u));
    std::string ply = "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\n";
    for (const char* q : {"float x", "float y", "float z", "uchar red", "uchar green", "uchar blue",
                          "ushort u", "ushort v", "ushort instance", "ushort class_id"})
      ply += std::string("property ") + q + "\n";
    put("huge.ply", ply + "end_header\n");
    std::string mat = "MATLAB 5.0 MAT-file, objrecon bench";
    mat.resize(116, ' ');
    mat += std::string(8, '\0') + std::string("\x00\x01", 2) + "IM";
    const std::string body = le32(6) + le32(8) + le32(6) + le32(0) + le32(5) + le32(8) +
                             le32(100000) + le32(100000) + le32(1) + le32(16) + "intrinsic_matrix" +
                             le32(9) + le32(0);
    put("huge.mat", mat + le32(14) + le32(static_cast<std::uint32_t>(body.size())) + body);
    { std::ofstream(p / "huge.obj"); }
    fs::resize_file(p / "huge.obj", 300ull << 20);  // sparse
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(dir(), ec);
    });
    return p;
  }());
  return d;
}

long peak_rss_kb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

template <typename F>
void refuse(benchmark::State& state, F&& read) {
  const long before = peak_rss_kb();
  for (auto _ : state) {
    try {
      read();
      state.SkipWithError("not refused");
      return;
    } catch (const io::IoError&) {
    }
  }
  state.counters["rss_growth_kB"] = static_cast<double>(peak_rss_kb() - before);
}

void BM_RefusePng20000(benchmark::State& s) {
  refuse(s, [] { (void)io::read_color(dir() / "huge.png"); });
}
void BM_RefusePly1e9(benchmark::State& s) {
  refuse(s, [] { (void)io::read_ply(dir() / "huge.ply"); });
}
void BM_RefuseMat1e10(benchmark::State& s) {
  refuse(s, [] { (void)io::read_ycbv_meta(dir() / "huge.mat"); });
}
void BM_RefuseObj300MB(benchmark::State& s) {
  refuse(s, [] { (void)io::read_obj(dir() / "huge.obj"); });
}

/// For scale: reading one real 640x480 colour frame and its meta.mat.
void BM_ReadRealColorPng(benchmark::State& state) {
  const fs::path f = fs::path(OBJRECON_DATA_DIR) / "ycbv/0001/000001-color.png";
  if (!fs::exists(f)) return state.SkipWithError("shared data missing");
  for (auto _ : state) benchmark::DoNotOptimize(io::read_color(f));
}
void BM_ReadRealMeta(benchmark::State& state) {
  const fs::path f = fs::path(OBJRECON_DATA_DIR) / "ycbv/0001/000001-meta.mat";
  if (!fs::exists(f)) return state.SkipWithError("shared data missing");
  for (auto _ : state) benchmark::DoNotOptimize(io::read_ycbv_meta(f));
}

BENCHMARK(BM_RefusePng20000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RefusePly1e9)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RefuseMat1e10)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RefuseObj300MB)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ReadRealColorPng)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadRealMeta)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
