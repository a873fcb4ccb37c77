#include "objrecon/core/rasterizer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "objrecon/core/camera.hpp"

namespace objrecon {

void RasterParams::validate() const {
  if (width <= 0 || height <= 0) {
    std::ostringstream os;
    os << "RasterParams: image size must be positive (width=" << width << ", height=" << height << ")";
    throw std::invalid_argument(os.str());
  }
  if (!(near > 0) || !std::isfinite(near)) {
    throw std::invalid_argument("RasterParams: near must be a positive finite distance, got " +
                                std::to_string(near));
  }
}

namespace {

/// A convex polygon in the camera frame: a triangle, or a quad after near-plane clipping.
struct Polygon {
  std::array<Eigen::Vector3d, 4> p;
  int n = 0;
};

/// Sutherland-Hodgman against the half-space z >= near.
Polygon clip_near(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                  double near) {
  const std::array<const Eigen::Vector3d*, 3> in{&a, &b, &c};
  Polygon out;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d& s = *in[i];
    const Eigen::Vector3d& e = *in[(i + 1) % 3];
    const bool s_in = s.z() >= near;
    const bool e_in = e.z() >= near;
    if (s_in) out.p[out.n++] = s;
    if (s_in != e_in) {
      const double t = (near - s.z()) / (e.z() - s.z());
      Eigen::Vector3d x = s + t * (e - s);
      x.z() = near;
      out.p[out.n++] = x;
    }
  }
  return out;
}

/// Affine function f(u, v) = a u + b v + c.
struct Affine {
  double a = 0, b = 0, c = 0;
  [[nodiscard]] double operator()(double u, double v) const { return a * u + b * v + c; }
};

/// Shared state of one render call.
struct Target {
  const Intrinsics& K;
  int width, height;
  double near;
  std::vector<double> zbuf;  // 0 = empty
  RenderResult& out;
};

/// Rasterises one face whose camera-frame corners are a, b, c.
void draw_face(Target& t, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
               std::uint16_t id, std::int32_t face) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double d = n.dot(a);  // plane: n . X = d
  if (d == 0 || n.squaredNorm() == 0) return;  // degenerate, or seen exactly edge-on
  const Polygon poly = clip_near(a, b, c, t.near);
  if (poly.n < 3) return;

  std::array<Eigen::Vector2d, 4> q;
  double umin = std::numeric_limits<double>::infinity(), umax = -umin, vmin = umin, vmax = -umin;
  for (int i = 0; i < poly.n; ++i) {
    q[i] = project(t.K, poly.p[i]);
    umin = std::min(umin, q[i].x());
    umax = std::max(umax, q[i].x());
    vmin = std::min(vmin, q[i].y());
    vmax = std::max(vmax, q[i].y());
  }
  double area2 = 0;
  for (int i = 0; i < poly.n; ++i) {
    const auto& p0 = q[i];
    const auto& p1 = q[(i + 1) % poly.n];
    area2 += p0.x() * p1.y() - p1.x() * p0.y();
  }
  if (area2 == 0 || !std::isfinite(area2)) return;
  const double s = area2 > 0 ? 1.0 : -1.0;  // accept both windings

  const int u0 = std::max(0, static_cast<int>(std::ceil(umin)));
  const int u1 = std::min(t.width - 1, static_cast<int>(std::floor(umax)));
  const int v0 = std::max(0, static_cast<int>(std::ceil(vmin)));
  const int v1 = std::min(t.height - 1, static_cast<int>(std::floor(vmax)));
  if (u0 > u1 || v0 > v1) return;

  // Edge functions, oriented so that the inside is >= 0.
  std::array<Affine, 4> edge;
  for (int i = 0; i < poly.n; ++i) {
    const auto& p0 = q[i];
    const auto& p1 = q[(i + 1) % poly.n];
    const double dx = p1.x() - p0.x(), dy = p1.y() - p0.y();
    edge[i] = {-dy * s, dx * s, (dy * p0.x() - dx * p0.y()) * s};
  }
  // 1/z along the ray r(u, v) = backproject(K, u, v, 1) is n . r / d, affine in (u, v).
  const Intrinsics& K = t.K;
  const Affine inv_z{n.x() / K.fx / d, (n.y() / K.fy - n.x() * K.skew / (K.fx * K.fy)) / d,
                     (n.z() - n.x() * K.cx / K.fx + n.x() * K.skew * K.cy / (K.fx * K.fy) -
                      n.y() * K.cy / K.fy) / d};
  const Eigen::Vector3f normal = n.normalized().cast<float>();

  for (int v = v0; v <= v1; ++v) {
    const double vd = v;
    for (int u = u0; u <= u1; ++u) {
      const double ud = u;
      bool inside = true;
      for (int i = 0; i < poly.n && inside; ++i) inside = edge[i](ud, vd) >= 0;
      if (!inside) continue;
      const double iz = inv_z(ud, vd);
      if (!(iz > 0)) continue;
      const double z = 1.0 / iz;
      if (z < t.near) continue;
      const std::size_t k = static_cast<std::size_t>(v) * t.width + u;
      if (t.zbuf[k] != 0 && z >= t.zbuf[k]) continue;
      t.zbuf[k] = z;
      t.out.owner.data[k] = id;
      t.out.normal.data[k] = normal;
      t.out.triangle.data[k] = face;
    }
  }
}

}  // namespace

RenderResult render(const std::vector<RenderObject>& objects, const Intrinsics& K,
                    const RasterParams& params) {
  params.validate();
  K.validate();
  RenderResult out;
  out.depth = DepthImage(params.width, params.height, 0.0f);
  out.owner = LabelImage(params.width, params.height, 0);
  out.normal = Image<Eigen::Vector3f>(params.width, params.height, Eigen::Vector3f::Zero());
  out.triangle = Image<std::int32_t>(params.width, params.height, -1);
  Target t{K, params.width, params.height, params.near,
           std::vector<double>(out.depth.size(), 0.0), out};

  std::vector<Eigen::Vector3d> cam;
  for (std::size_t oi = 0; oi < objects.size(); ++oi) {
    const RenderObject& obj = objects[oi];
    if (obj.mesh == nullptr) {
      throw std::invalid_argument("render: object " + std::to_string(oi) + " has a null mesh");
    }
    if (obj.id == 0) {
      throw std::invalid_argument("render: object " + std::to_string(oi) + " has id 0 (reserved)");
    }
    const TriangleMesh& m = *obj.mesh;
    const int nv = static_cast<int>(m.vertices.size());
    for (const auto& f : m.faces) {
      if (f.minCoeff() < 0 || f.maxCoeff() >= nv) {
        throw std::invalid_argument("render: object " + std::to_string(oi) +
                                    " has a face index out of range (" + std::to_string(nv) +
                                    " vertices)");
      }
    }
    cam.resize(m.vertices.size());
    for (std::size_t i = 0; i < m.vertices.size(); ++i) cam[i] = obj.T_cam_obj * m.vertices[i].cast<double>();
    for (std::size_t fi = 0; fi < m.faces.size(); ++fi) {
      const auto& f = m.faces[fi];
      draw_face(t, cam[f[0]], cam[f[1]], cam[f[2]], obj.id, static_cast<std::int32_t>(fi));
    }
  }
  for (std::size_t k = 0; k < t.zbuf.size(); ++k) out.depth.data[k] = static_cast<float>(t.zbuf[k]);
  return out;
}

}  // namespace objrecon
