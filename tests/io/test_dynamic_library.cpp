// io::DynamicLibrary, and the image codecs that io loads through it on first use.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "objrecon/io/dynamic_library.hpp"
#include "objrecon/io/image_io.hpp"

namespace objrecon::io {
namespace {

std::string maps() {
  std::ifstream in("/proc/self/maps");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(DynamicLibrary, OpensTheFirstCandidateThatLoads) {
  const auto lib = DynamicLibrary::open({"libobjrecon-no-such-library.so", "libz.so.1"}, "zlib");
  EXPECT_EQ(lib.path(), "libz.so.1");
  using VersionFn = const char* (*)();
  const std::string v = lib.function<VersionFn>("zlibVersion")();
  EXPECT_EQ(v.substr(0, 2), "1.") << v;
}

TEST(DynamicLibrary, NamesWhatAndEveryCandidateWhenNoneLoads) {
  try {
    (void)DynamicLibrary::open(
        {"libobjrecon-missing-a.so", "/nonexistent/libobjrecon-missing-b.so"}, "the thing");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("cannot load the thing"), std::string::npos) << m;
    EXPECT_NE(m.find("libobjrecon-missing-a.so"), std::string::npos) << m;
    EXPECT_NE(m.find("/nonexistent/libobjrecon-missing-b.so"), std::string::npos) << m;
  }
  EXPECT_THROW((void)DynamicLibrary::open({}, "nothing"), std::invalid_argument);
}

TEST(DynamicLibrary, AMissingSymbolNamesTheLibrary) {
  const auto lib = DynamicLibrary::open({"libz.so.1"}, "zlib");
  try {
    (void)lib.symbol("objrecon_no_such_symbol");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("libz.so.1: has no symbol objrecon_no_such_symbol"),
              std::string::npos)
        << e.what();
  }
}

TEST(DynamicLibrary, FolderOfObjectIsWhereTheLibraryLies) {
  // read_color lives in libobjrecon_io (shared build) or in this executable (static build).
  const auto dir = folder_of_object(reinterpret_cast<const void*>(&read_color));
  ASSERT_FALSE(dir.empty());
  EXPECT_TRUE(std::filesystem::is_directory(dir)) << dir;
  EXPECT_TRUE(folder_of_object(nullptr).empty());
}

// This binary does not link imgcodecs: io must load it with its codecs module on the first image,
// and not before.
TEST(ImageCodecs, AreLoadedOnFirstUseAndRoundTrip) {
  EXPECT_EQ(maps().find("libopencv_imgcodecs"), std::string::npos)
      << "imgcodecs loaded at start-up";
  const auto dir =
      std::filesystem::temp_directory_path() / ("objrecon-codecs-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  ColorImage img(7, 5);
  for (int v = 0; v < 5; ++v)
    for (int u = 0; u < 7; ++u)
      img.at(u, v) =
          Rgb8{static_cast<std::uint8_t>(30 * u), static_cast<std::uint8_t>(40 * v), 200};
  write_color_png(dir / "c.png", img);
  const ColorImage back = read_color(dir / "c.png");
  std::filesystem::remove_all(dir);
  EXPECT_EQ(back.data, img.data);
  const std::string m = maps();
  EXPECT_NE(m.find("libobjrecon_io_codecs.so"), std::string::npos);
  EXPECT_NE(m.find("libopencv_imgcodecs"), std::string::npos);
}

}  // namespace
}  // namespace objrecon::io
