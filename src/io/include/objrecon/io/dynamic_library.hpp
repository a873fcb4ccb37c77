// A shared library opened at run time (dlopen), so that the tool does not load what a command
// does not use: OpenCV's image codecs (GDAL and ~140 libraries behind them) and OSMesa (LLVM)
// cost ~0.2 s of CPU time and ~85 MB at every start otherwise.
//
// Lifetime: a DynamicLibrary is never closed. Its handle stays valid until the process exits,
// so function pointers taken from it stay valid too (Mesa and GDAL are not safe to unload).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace objrecon::io {

class DynamicLibrary {
 public:
  /// Opens the first of `candidates` (paths, or names for the loader's search path) that loads.
  /// Throws std::runtime_error naming `what`, each candidate tried and the loader's messages.
  [[nodiscard]] static DynamicLibrary open(const std::vector<std::string>& candidates,
                                           const std::string& what);

  /// The address of `name`; throws std::runtime_error naming the library when it is missing.
  [[nodiscard]] void* symbol(const char* name) const;
  template <typename F>
  [[nodiscard]] F function(const char* name) const {
    return reinterpret_cast<F>(symbol(name));
  }
  /// What was opened (the candidate that loaded).
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  DynamicLibrary(void* handle, std::string path) : handle_(handle), path_(std::move(path)) {}
  void* handle_;
  std::string path_;
};

/// The folder of the loaded object (shared library or executable) that holds `address`; empty
/// when the loader cannot tell.
[[nodiscard]] std::filesystem::path folder_of_object(const void* address);

}  // namespace objrecon::io
