// A progress bar on stderr: redrawn in place on a terminal, a line per 10 % otherwise.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdio>
#include <string>

namespace objrecon::app {

class ProgressBar {
 public:
  explicit ProgressBar(std::string what) : what_(std::move(what)), tty_(isatty(STDERR_FILENO) != 0) {}
  void update(std::size_t done, std::size_t total) {
    if (tty_) {
      const int width = 30;
      const int fill = total ? static_cast<int>(width * done / total) : 0;
      std::fprintf(stderr, "\r[%s%s] %zu/%zu %s", std::string(static_cast<std::size_t>(fill), '#').c_str(),
                   std::string(static_cast<std::size_t>(width - fill), '.').c_str(), done, total, what_.c_str());
      std::fflush(stderr);
      drawn_ = true;
      return;
    }
    const std::size_t decile = total ? 10 * done / total : done;
    if (decile != last_ || done == total) {
      std::fprintf(stderr, "%zu/%zu %s\n", done, total, what_.c_str());
      last_ = decile;
    }
  }
  void finish() {
    if (tty_ && drawn_) std::fprintf(stderr, "\n");
    drawn_ = false;
  }

 private:
  std::string what_;
  bool tty_;
  bool drawn_ = false;
  std::size_t last_ = static_cast<std::size_t>(-1);
};

}  // namespace objrecon::app
