#include "objrecon/ros/bridge.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace objrecon::ros_bridge {

namespace {

[[noreturn]] void fail(const char* what, const std::string& problem) {
  throw std::invalid_argument(std::string(what) + ": " + problem);
}

/// Checks the buffer geometry for `bpp` bytes per pixel.
void check_layout(const ImageView& img, std::size_t bpp, const char* what) {
  if (img.width == 0 || img.height == 0) {
    fail(what,
         "empty image (" + std::to_string(img.width) + "x" + std::to_string(img.height) + ")");
  }
  if (img.width > 65535 || img.height > 65535) {
    fail(what, "image larger than 65535 pixels on a side (" + std::to_string(img.width) + "x" +
                   std::to_string(img.height) + ")");
  }
  const std::size_t row = static_cast<std::size_t>(img.width) * bpp;
  if (img.step < row) {
    fail(what, "step " + std::to_string(img.step) + " is shorter than a row of " +
                   std::to_string(img.width) + " " + img.encoding + " pixels (" +
                   std::to_string(row) + " bytes)");
  }
  const std::size_t need = static_cast<std::size_t>(img.step) * img.height;
  if (img.data == nullptr || img.size < need) {
    fail(what, "data holds " + std::to_string(img.size) + " bytes, step x height needs " +
                   std::to_string(need));
  }
}

std::uint16_t load_u16(const std::uint8_t* p, bool big_endian) {
  return big_endian ? static_cast<std::uint16_t>((p[0] << 8) | p[1])
                    : static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

float load_f32(const std::uint8_t* p, bool big_endian) {
  std::uint8_t b[4];
  if (big_endian) {
    b[0] = p[3], b[1] = p[2], b[2] = p[1], b[3] = p[0];
  } else {
    std::memcpy(b, p, 4);
  }
  float f;
  std::memcpy(&f, b, 4);
  return f;
}

void store_f32(std::uint8_t* p, float f) { std::memcpy(p, &f, 4); }

void store_u16(std::uint8_t* p, std::uint16_t x) {
  p[0] = static_cast<std::uint8_t>(x & 0xff);
  p[1] = static_cast<std::uint8_t>(x >> 8);
}

bool finite_all(const std::array<double, 9>& k) {
  for (double x : k) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

}  // namespace

void BridgeParams::validate() const {
  if (!(std::isfinite(depth_units_per_metre) && depth_units_per_metre > 0)) {
    throw std::invalid_argument("BridgeParams: depth_units_per_metre must be finite and > 0");
  }
}

ColorImage color_from_view(const ImageView& img) {
  const char* what = "colour image";
  const bool rgb = img.encoding == "rgb8";
  if (!rgb && img.encoding != "bgr8") {
    fail(what, "encoding '" + img.encoding + "' is not supported (expected rgb8 or bgr8)");
  }
  check_layout(img, 3, what);
  ColorImage out(static_cast<int>(img.width), static_cast<int>(img.height));
  for (int v = 0; v < out.height; ++v) {
    const std::uint8_t* row = img.data + static_cast<std::size_t>(v) * img.step;
    for (int u = 0; u < out.width; ++u) {
      const std::uint8_t* p = row + 3 * static_cast<std::size_t>(u);
      out.at(u, v) = rgb ? Rgb8{p[0], p[1], p[2]} : Rgb8{p[2], p[1], p[0]};
    }
  }
  return out;
}

DepthImage depth_from_view(const ImageView& img, const BridgeParams& params) {
  params.validate();
  const char* what = "depth image";
  const bool u16 = img.encoding == "16UC1" || img.encoding == "mono16";
  if (!u16 && img.encoding != "32FC1") {
    fail(what, "encoding '" + img.encoding + "' is not supported (expected 16UC1 or 32FC1)");
  }
  check_layout(img, u16 ? 2 : 4, what);
  DepthImage out(static_cast<int>(img.width), static_cast<int>(img.height));
  // The same arithmetic as objrecon::io's PNG reader (value times the float reciprocal), so a
  // 16-bit frame published from a file gives the bytes `objrecon run` reads.
  const float inv = static_cast<float>(1.0 / params.depth_units_per_metre);
  for (int v = 0; v < out.height; ++v) {
    const std::uint8_t* row = img.data + static_cast<std::size_t>(v) * img.step;
    float* dst = out.data.data() + out.index(0, v);
    for (int u = 0; u < out.width; ++u) {
      if (u16) {
        dst[u] =
            static_cast<float>(load_u16(row + 2 * static_cast<std::size_t>(u), img.big_endian)) *
            inv;
      } else {
        const float z = load_f32(row + 4 * static_cast<std::size_t>(u), img.big_endian);
        dst[u] = std::isfinite(z) && z > 0.0f ? z : 0.0f;
      }
    }
  }
  return out;
}

Intrinsics intrinsics_from_k(const std::array<double, 9>& K) {
  if (!finite_all(K)) fail("camera_info", "K has a non-finite value (NaN or infinite)");
  if (K[3] != 0.0 || K[6] != 0.0 || K[7] != 0.0 || K[8] != 1.0) {
    fail("camera_info",
         "K is not a pinhole matrix [fx s cx; 0 fy cy; 0 0 1] (all zero = uncalibrated?)");
  }
  Intrinsics in;
  in.fx = K[0];
  in.skew = K[1];
  in.cx = K[2];
  in.fy = K[4];
  in.cy = K[5];
  try {
    in.validate();
  } catch (const std::exception& e) {
    fail("camera_info", std::string("K: ") + e.what());
  }
  return in;
}

Frame make_frame(const ImageView& color, const ImageView& depth, const CameraInfoView& info,
                 const BridgeParams& params) {
  Frame f;
  f.color = color_from_view(color);
  f.depth = depth_from_view(depth, params);
  if (!f.depth.same_size(f.color)) {
    fail("depth image", std::to_string(f.depth.width) + "x" + std::to_string(f.depth.height) +
                            " differs from the colour image's " + std::to_string(f.color.width) +
                            "x" + std::to_string(f.color.height) +
                            " (depth must be registered to colour)");
  }
  if ((info.width != 0 || info.height != 0) &&
      !f.color.same_size(static_cast<int>(info.width), static_cast<int>(info.height))) {
    fail("camera_info", std::to_string(info.width) + "x" + std::to_string(info.height) +
                            " differs from the colour image's " + std::to_string(f.color.width) +
                            "x" + std::to_string(f.color.height));
  }
  f.intrinsics = intrinsics_from_k(info.K);
  return f;
}

std::vector<CloudField> cloud_fields() {
  return {{"x", 0, FieldType::Float32},        {"y", 4, FieldType::Float32},
          {"z", 8, FieldType::Float32},        {"rgb", 12, FieldType::Float32},
          {"instance", 16, FieldType::Uint16}, {"class_id", 18, FieldType::Uint16},
          {"u", 20, FieldType::Uint16},        {"v", 22, FieldType::Uint16}};
}

float pack_rgb(Rgb8 c) {
  const std::uint32_t bits =
      (static_cast<std::uint32_t>(c.r) << 16) | (static_cast<std::uint32_t>(c.g) << 8) | c.b;
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

Rgb8 unpack_rgb(float rgb) {
  std::uint32_t bits;
  std::memcpy(&bits, &rgb, 4);
  return {static_cast<std::uint8_t>((bits >> 16) & 0xff),
          static_cast<std::uint8_t>((bits >> 8) & 0xff), static_cast<std::uint8_t>(bits & 0xff)};
}

PackedCloud pack_cloud(const FrameReconstruction& rec) {
  std::size_t n = 0;
  for (const auto& o : rec.objects) n += o.points.size();
  PackedCloud c;
  c.width = static_cast<std::uint32_t>(n);
  c.point_step = kPointStep;
  c.fields = cloud_fields();
  c.data.resize(n * kPointStep);
  std::uint8_t* p = c.data.data();
  for (const auto& o : rec.objects) {
    for (const ObjectPoint& q : o.points) {
      store_f32(p + 0, q.p.x());
      store_f32(p + 4, q.p.y());
      store_f32(p + 8, q.p.z());
      store_f32(p + 12, pack_rgb(q.color));
      store_u16(p + 16, q.instance);
      store_u16(p + 18, q.class_id);
      store_u16(p + 20, q.u);
      store_u16(p + 22, q.v);
      p += kPointStep;
    }
  }
  return c;
}

std::vector<ObjectLabel> object_labels(const FrameReconstruction& rec) {
  std::vector<ObjectLabel> out;
  for (const auto& o : rec.objects) {
    if (o.points.empty()) continue;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const ObjectPoint& q : o.points) sum += q.p.cast<double>();
    ObjectLabel l;
    l.instance = o.id;
    l.class_id = o.class_id;
    l.text =
        (o.class_name.empty() ? std::string("object") : o.class_name) + " #" + std::to_string(o.id);
    l.centroid = (sum / static_cast<double>(o.points.size())).cast<float>();
    l.points = o.points.size();
    out.push_back(std::move(l));
  }
  return out;
}

}  // namespace objrecon::ros_bridge
