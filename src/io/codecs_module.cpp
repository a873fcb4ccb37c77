// libobjrecon_io_codecs.so: OpenCV's image codecs behind a small C interface, loaded by
// objrecon::io on the first image it decodes or encodes (codecs.cpp). imgcodecs links GDAL,
// GDCM, OpenEXR and ~140 libraries in all; keeping them out of libobjrecon_io means a command
// that refuses its input, or reads no image, never loads them.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#define OBJRECON_CODECS_API extern "C" __attribute__((visibility("default")))

/// Bumped whenever a signature below changes; codecs.cpp refuses a module of another version.
OBJRECON_CODECS_API int objrecon_io_codecs_abi() { return 1; }

/// cv::imdecode. 1: decoded (out may still be empty: not an image); 0: OpenCV threw, *error says
/// why.
OBJRECON_CODECS_API int objrecon_io_codecs_decode(const cv::Mat* buf, int flags, cv::Mat* out,
                                                  std::string* error) {
  try {
    *out = cv::imdecode(*buf, flags);
    return 1;
  } catch (const cv::Exception& e) {
    *error = e.what();
    return 0;
  }
}

/// cv::imencode. 1: encoded; 0: failed, *error says why (empty when OpenCV gave no reason).
OBJRECON_CODECS_API int objrecon_io_codecs_encode(const char* ext, const cv::Mat* img,
                                                  const std::vector<int>* params,
                                                  std::vector<unsigned char>* out,
                                                  std::string* error) {
  try {
    return cv::imencode(ext, *img, *out, *params) ? 1 : 0;
  } catch (const cv::Exception& e) {
    *error = e.what();
    return 0;
  }
}
