#include "objrecon/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <system_error>

#include "objrecon/io/frame_source.hpp"

namespace objrecon::io {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const fs::path& path, const std::string& what, int err) {
  throw IoError(path.string() + ": " + what + " (" + std::strerror(err) + ")");
}

/// Owns a temporary file descriptor; removes the file unless released.
class TempFile {
 public:
  explicit TempFile(const fs::path& target) {
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    name_ = (dir / ("." + target.filename().string() + ".tmp.XXXXXX")).string();
    fd_ = ::mkstemp(name_.data());
    if (fd_ < 0) fail(target, "cannot create a temporary file in " + dir.string(), errno);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  ~TempFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!released_) ::unlink(name_.c_str());
  }
  [[nodiscard]] int fd() const { return fd_; }
  [[nodiscard]] const std::string& name() const { return name_; }
  /// Closes the descriptor; returns errno on failure, 0 on success.
  int close() {
    const int rc = ::close(fd_);
    fd_ = -1;
    return rc == 0 ? 0 : errno;
  }
  void release() { released_ = true; }

 private:
  std::string name_;
  int fd_ = -1;
  bool released_ = false;
};

}  // namespace

void write_bytes_atomic(const fs::path& path, std::string_view bytes) {
  if (path.empty()) throw IoError("write_bytes_atomic: empty path");
  if (!path.has_filename()) throw IoError(path.string() + ": not a file path");
  TempFile tmp(path);
  const char* p = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(tmp.fd(), p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(path, "write failed", errno);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fchmod(tmp.fd(), 0644) != 0) fail(path, "cannot set permissions", errno);
  if (const int err = tmp.close(); err != 0) fail(path, "close failed", err);
  if (std::rename(tmp.name().c_str(), path.c_str()) != 0)
    fail(path, "cannot rename the temporary file", errno);
  tmp.release();
}

void write_text_atomic(const fs::path& path, const std::string& text) {
  write_bytes_atomic(path, text);
}

std::string read_file_bytes(const fs::path& path) {
  std::string bytes;
  read_file_bytes(path, bytes);
  return bytes;
}

void read_file_bytes(const fs::path& path, std::string& bytes) {
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (!fs::exists(st)) throw IoError(path.string() + ": file does not exist");
  if (fs::is_directory(st)) throw IoError(path.string() + ": is a directory, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path.string() + ": cannot open for reading");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw IoError(path.string() + ": cannot determine the file size");
  in.seekg(0, std::ios::beg);
  bytes.resize(static_cast<std::size_t>(size));
  if (size > 0 && !in.read(bytes.data(), size)) throw IoError(path.string() + ": read failed");
}

bool read_file_prefix(const fs::path& path, std::size_t n, std::string& out) {
  std::ifstream in(path, std::ios::binary);
  out.clear();
  if (!in) return false;
  out.resize(n);
  in.read(out.data(), static_cast<std::streamsize>(n));
  out.resize(static_cast<std::size_t>(in.gcount()));
  return true;
}

}  // namespace objrecon::io
