#pragma once
// Private to the OpenCV DNN stages (objrecon::segment_dnn, objrecon::vjtr_dnn); not installed.

#include <opencv2/core.hpp>

namespace objrecon {

/// Sets OpenCV's thread pool for a scope and restores it (threads == 0 or already that size: no
/// change; resizing the pool is not free, e.g. TBB re-creates its arena).
class OpenCvThreadScope {
 public:
  explicit OpenCvThreadScope(int threads)
      : prev_(cv::getNumThreads()), set_(threads > 0 && threads != prev_) {
    if (set_) cv::setNumThreads(threads);
  }
  ~OpenCvThreadScope() {
    if (set_) cv::setNumThreads(prev_);
  }
  OpenCvThreadScope(const OpenCvThreadScope&) = delete;
  OpenCvThreadScope& operator=(const OpenCvThreadScope&) = delete;

 private:
  int prev_;
  bool set_;
};

}  // namespace objrecon
