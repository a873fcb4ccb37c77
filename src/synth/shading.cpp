#include "objrecon/synth/shading.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <stdexcept>

#include "objrecon/core/camera.hpp"
#include "procedural.hpp"

namespace objrecon::synth {
namespace {

/// Per visible object: what the shading of its pixels needs, in the camera frame.
struct ObjectShading {
  detail::Surface surface;
  const TriangleMesh* mesh = nullptr;
  const ColorImage* texture = nullptr;  ///< Set for UV-textured meshes.
  std::vector<Eigen::Vector3f> vertices, normals;  ///< Camera frame (textured meshes only).
  double specular = 0, shininess = 32;
  double min_ndh = 1;  ///< Below this n.h the highlight is under 1/1024 of the light: skipped.
};

std::uint8_t to_u8(float x) { return static_cast<std::uint8_t>(std::clamp(x + 0.5f, 0.0f, 255.0f)); }

/// Depth of the shadow casters seen from far away along the light direction (nearly parallel
/// projection), fitted around their bounding sphere.
struct ShadowMap {
  DepthImage depth;
  Intrinsics K;
  Eigen::Isometry3d T_light_cam = Eigen::Isometry3d::Identity();
  double texel_m = 0;  ///< Size of a texel at the casters, metres.

  /// Share of light reaching camera-frame point X (PCF over a 3 x 3 grid of radius r texels).
  [[nodiscard]] double visibility(const Eigen::Vector3d& X, double tan_incidence, double r) const {
    const Eigen::Vector3d Y = T_light_cam * X;
    const double u = K.fx * Y.x() / Y.z() + K.cx, v = K.fy * Y.y() / Y.z() + K.cy;
    const double bias = std::min(0.02, 0.002 + 1.5 * texel_m * (1 + r) * std::min(tan_incidence, 10.0));
    int lit = 0, n = 0;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int iu = static_cast<int>(std::floor(u + dx * r + 0.5));
        const int iv = static_cast<int>(std::floor(v + dy * r + 0.5));
        ++n;
        if (!depth.inside(iu, iv)) {
          ++lit;
          continue;
        }
        const float z = depth.at(iu, iv);
        lit += (z == 0 || Y.z() <= z + bias) ? 1 : 0;
      }
    }
    return static_cast<double>(lit) / n;
  }
};

constexpr int kShadowMapSize = 640;

/// Separable Gaussian blur of a w x h image in place, radius ceil(2.5 sigma), border clamped.
void gaussian_blur(std::vector<Eigen::Array3f>& img, int w, int h, double sigma) {
  const int r = std::max(1, static_cast<int>(std::ceil(2.5 * sigma)));
  std::vector<float> k(static_cast<std::size_t>(2 * r + 1));
  float sum = 0;
  for (int i = -r; i <= r; ++i) {
    sum += k[static_cast<std::size_t>(i + r)] = static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma)));
  }
  for (auto& x : k) x /= sum;
  auto at = [w](int u, int v) {
    return static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u);
  };
  std::vector<Eigen::Array3f> tmp(img.size());
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      Eigen::Array3f acc = Eigen::Array3f::Zero();
      for (int i = -r; i <= r; ++i) acc += k[static_cast<std::size_t>(i + r)] * img[at(std::clamp(u + i, 0, w - 1), v)];
      tmp[at(u, v)] = acc;
    }
  }
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      Eigen::Array3f acc = Eigen::Array3f::Zero();
      for (int i = -r; i <= r; ++i) acc += k[static_cast<std::size_t>(i + r)] * tmp[at(u, std::clamp(v + i, 0, h - 1))];
      img[at(u, v)] = acc;
    }
  }
}

/// The shadow map of the casters among `objs` (camera frame), light towards `light_dir`.
ShadowMap shadow_map(const Scene& scene, const std::vector<RenderObject>& objs, const Eigen::Vector3d& light_dir) {
  std::vector<RenderObject> casters;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t i = 0; i < objs.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    if (!o.casts_shadow || objs[i].mesh->vertices.empty()) continue;
    casters.push_back(objs[i]);
    if (o.shadow_mesh && !o.shadow_mesh->empty()) casters.back().mesh = o.shadow_mesh.get();
    for (const auto& v : casters.back().mesh->vertices) {
      const Eigen::Vector3d p = objs[i].T_cam_obj * v.cast<double>();
      lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    }
  }
  ShadowMap sm;
  if (casters.empty()) return sm;
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double radius = 0.5 * (hi - lo).norm() + 0.01, dist = 20.0;
  const Eigen::Vector3d f = -light_dir.normalized();  // looks along the light
  const Eigen::Vector3d a = std::abs(f.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  Eigen::Matrix3d R_cam_light;
  R_cam_light.col(2) = f;
  R_cam_light.col(0) = f.cross(a).normalized();
  R_cam_light.col(1) = f.cross(R_cam_light.col(0));
  Eigen::Isometry3d T_cam_light = Eigen::Isometry3d::Identity();
  T_cam_light.linear() = R_cam_light;
  T_cam_light.translation() = centre - dist * f;
  sm.T_light_cam = T_cam_light.inverse();
  const double half = 0.5 * kShadowMapSize;
  const double focal = half * (dist - radius) / radius;
  sm.K = {focal, focal, half - 0.5, half - 0.5, 0};
  sm.texel_m = dist / focal;
  for (auto& c : casters) c.T_cam_obj = sm.T_light_cam * c.T_cam_obj;
  RasterParams rp;
  rp.width = rp.height = kShadowMapSize;
  rp.near = dist - 2 * radius;
  sm.depth = render(casters, sm.K, rp).depth;
  return sm;
}

}  // namespace

Eigen::Vector3f sample_bilinear(const ColorImage& tex, float u, float v) {
  if (tex.empty()) throw std::invalid_argument("sample_bilinear: empty texture");
  const float x = std::clamp(u * static_cast<float>(tex.width) - 0.5f, 0.0f, static_cast<float>(tex.width - 1));
  const float y =
      std::clamp((1.0f - v) * static_cast<float>(tex.height) - 0.5f, 0.0f, static_cast<float>(tex.height - 1));
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);  // x, y >= 0: truncation is floor
  const int x1 = std::min(x0 + 1, tex.width - 1), y1 = std::min(y0 + 1, tex.height - 1);
  const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
  auto px = [&](int i, int j) {
    const Rgb8 c = tex.data[tex.index(i, j)];
    return Eigen::Vector3f(c.r, c.g, c.b);
  };
  return (1 - fy) * ((1 - fx) * px(x0, y0) + fx * px(x1, y0)) + fy * ((1 - fx) * px(x0, y1) + fx * px(x1, y1));
}

Eigen::Vector3d barycentric(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                            const Eigen::Vector3d& X) {
  const Eigen::Vector3d e0 = b - a, e1 = c - a, p = X - a;
  const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1), d20 = p.dot(e0), d21 = p.dot(e1);
  const double det = d00 * d11 - d01 * d01;
  if (!(std::abs(det) > 1e-30)) return {1, 0, 0};
  const double wb = (d11 * d20 - d01 * d21) / det, wc = (d00 * d21 - d01 * d20) / det;
  return {1 - wb - wc, wb, wc};
}

TriangleMesh clustered(const TriangleMesh& mesh, double cell_m) {
  if (!(cell_m > 0)) throw std::invalid_argument("clustered: cell_m must be > 0 metres");
  std::unordered_map<std::uint64_t, int> cell_of;
  std::vector<int> remap(mesh.vertices.size());
  std::vector<Eigen::Vector3d> sum;
  std::vector<int> count;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3f& v = mesh.vertices[i];
    std::uint64_t key = 0;
    for (int k = 0; k < 3; ++k) {
      const auto c = static_cast<std::int64_t>(std::floor(v[k] / cell_m)) + (1 << 20);
      key = (key << 21) | (static_cast<std::uint64_t>(c) & 0x1fffff);
    }
    const auto [it, added] = cell_of.emplace(key, static_cast<int>(sum.size()));
    if (added) sum.emplace_back(Eigen::Vector3d::Zero()), count.push_back(0);
    remap[i] = it->second;
    sum[static_cast<std::size_t>(it->second)] += v.cast<double>();
    ++count[static_cast<std::size_t>(it->second)];
  }
  TriangleMesh out;
  for (std::size_t c = 0; c < sum.size(); ++c) out.vertices.push_back((sum[c] / count[c]).cast<float>());
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3i g(remap[static_cast<std::size_t>(f[0])], remap[static_cast<std::size_t>(f[1])],
                            remap[static_cast<std::size_t>(f[2])]);
    if (g[0] != g[1] && g[1] != g[2] && g[0] != g[2]) out.faces.push_back(g);
  }
  return out;
}

std::vector<Eigen::Vector3f> vertex_normals(const TriangleMesh& mesh) {
  std::vector<Eigen::Vector3f> n(mesh.vertices.size(), Eigen::Vector3f::Zero());
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3f& a = mesh.vertices[static_cast<std::size_t>(f[0])];
    const Eigen::Vector3f w = (mesh.vertices[static_cast<std::size_t>(f[1])] - a)
                                  .cross(mesh.vertices[static_cast<std::size_t>(f[2])] - a);  // |w| = 2 area
    for (int k = 0; k < 3; ++k) n[static_cast<std::size_t>(f[k])] += w;
  }
  for (auto& v : n) {
    const float len = v.norm();
    if (len > 0) v /= len;
  }
  return n;
}

ColorImage shade_blinn_phong(const Scene& scene, const Eigen::Isometry3d& T_cam_world, const RenderResult& view,
                             const std::vector<RenderObject>& objs, Rng& rng) {
  if (objs.size() > scene.objects.size()) throw std::invalid_argument("shade_blinn_phong: more objects than the scene");
  const Lighting& L = scene.lighting;
  std::vector<char> seen(objs.size() + 1, 0);
  for (const std::uint16_t id : view.owner.data) {
    if (id <= objs.size()) seen[id] = 1;
  }
  std::vector<ObjectShading> sh(objs.size());
  for (std::size_t i = 0; i < objs.size(); ++i) {
    if (!seen[i + 1]) continue;
    const Material& m = scene.objects[i].material;
    ObjectShading& s = sh[i];
    s.surface = detail::make_surface(m, objs[i].T_cam_obj);
    s.mesh = objs[i].mesh;
    s.specular = m.specular;
    s.shininess = m.shininess;
    s.min_ndh = m.shininess > 0 ? std::exp(std::log(1.0 / 1024) / m.shininess) : 0.0;
    if (m.texture && !m.texture->empty() && s.mesh->has_uvs()) {
      s.texture = m.texture.get();
      const Eigen::Matrix3f R = objs[i].T_cam_obj.linear().cast<float>();
      const Eigen::Vector3f t = objs[i].T_cam_obj.translation().cast<float>();
      s.vertices.reserve(s.mesh->vertices.size());
      for (const auto& v : s.mesh->vertices) s.vertices.push_back(R * v + t);
      s.normals = vertex_normals(*s.mesh);
      for (auto& n : s.normals) n = R * n;
    }
  }
  const Eigen::Vector3d light_dir = T_cam_world.linear() * scene.light_world.normalized();
  const double shadow = std::clamp(L.shadow, 0.0, 1.0);
  const ShadowMap sm = shadow > 0 ? shadow_map(scene, objs, light_dir) : ShadowMap{};
  const Eigen::Array3d gain = L.gain.array() * 255.0;
  ColorImage out(view.depth.width, view.depth.height, L.background);
  std::vector<Eigen::Array3f> lin(out.size());  // before blur, noise and quantisation
  std::vector<Eigen::Vector3d> ray(static_cast<std::size_t>(view.depth.width));
  for (int v = 0; v < view.depth.height; ++v) {
    for (int u = 0; u < view.depth.width; ++u) ray[u] = pixel_ray(scene.K, u, v);
    for (int u = 0; u < view.depth.width; ++u) {
      const std::size_t k = view.depth.index(u, v);
      const std::uint16_t id = view.owner.data[k];
      Eigen::Array3d c;
      if (id != 0 && id <= objs.size()) {
        const ObjectShading& s = sh[id - 1];
        const Eigen::Vector3d X = ray[u] * static_cast<double>(view.depth.data[k]);
        Eigen::Vector3d n = view.normal.data[k].cast<double>();
        const bool back = n.dot(X) > 0;  // a back face: shade the side the camera sees
        Eigen::Array3d albedo;
        const std::int32_t tri = view.triangle.data[k];
        if (s.texture != nullptr && tri >= 0) {
          const Eigen::Vector3i& f = s.mesh->faces[static_cast<std::size_t>(tri)];
          const Eigen::Vector3i& ft = s.mesh->face_uvs[static_cast<std::size_t>(tri)];
          const Eigen::Vector3d w = barycentric(s.vertices[f[0]].cast<double>(), s.vertices[f[1]].cast<double>(),
                                                s.vertices[f[2]].cast<double>(), X);
          const Eigen::Vector2f uv = static_cast<float>(w[0]) * s.mesh->uvs[ft[0]] +
                                     static_cast<float>(w[1]) * s.mesh->uvs[ft[1]] +
                                     static_cast<float>(w[2]) * s.mesh->uvs[ft[2]];
          albedo = sample_bilinear(*s.texture, uv.x(), uv.y()).cast<double>().array() * (1.0 / 255.0);
          const Eigen::Vector3d ns = (w[0] * s.normals[f[0]].cast<double>() + w[1] * s.normals[f[1]].cast<double>() +
                                      w[2] * s.normals[f[2]].cast<double>());
          if (ns.squaredNorm() > 1e-12) n = ns.normalized();
        } else {
          const Rgb8 a = detail::pattern_albedo(s.surface, X);
          albedo = Eigen::Array3d(a.r, a.g, a.b) * (1.0 / 255.0);
        }
        if (back) n = -n;
        const double ndl = std::max(0.0, n.dot(light_dir));
        double direct = ndl;
        if (ndl > 0 && !sm.depth.empty()) {
          const double tan_inc = std::sqrt(std::max(0.0, 1 - ndl * ndl)) / std::max(ndl, 1e-3);
          direct *= 1 - shadow * (1 - sm.visibility(X, tan_inc, L.shadow_softness));
        }
        Eigen::Array3d lit = albedo * (L.ambient.array() + L.light.array() * direct);
        if (s.specular > 0 && direct > 0) {
          const Eigen::Vector3d h = (light_dir - X.normalized()).normalized();
          const double ndh = n.dot(h);
          if (ndh > s.min_ndh) lit += s.specular * std::pow(ndh, s.shininess) * (direct / ndl) * L.light.array();
        }
        c = lit * gain;
      } else {
        c = Eigen::Array3d(L.background.r, L.background.g, L.background.b);
      }
      lin[k] = c.cast<float>();
    }
  }
  if (L.blur_sigma_px > 0) gaussian_blur(lin, view.depth.width, view.depth.height, L.blur_sigma_px);
  // Tone curve 255 (c / 255)^(1 / gamma), tabulated (linear between 1024 samples over [0, 255]).
  const bool tone = L.gamma != 1.0;
  std::vector<float> curve;
  if (tone) {
    curve.resize(1025);
    for (int i = 0; i <= 1024; ++i) {
      curve[static_cast<std::size_t>(i)] = static_cast<float>(255.0 * std::pow(i / 1024.0, 1.0 / L.gamma));
    }
  }
  for (std::size_t k = 0; k < lin.size(); ++k) {
    Eigen::Array3f c = lin[k];
    if (tone) {
      for (int ch = 0; ch < 3; ++ch) {
        const float x = std::clamp(c[ch] * (1024.0f / 255.0f), 0.0f, 1023.999f);
        const auto i = static_cast<std::size_t>(x);
        const float f = x - static_cast<float>(i);
        c[ch] = (1 - f) * curve[i] + f * curve[i + 1];
      }
    }
    if (L.noise_sigma > 0) {
      for (int ch = 0; ch < 3; ++ch) c[ch] += static_cast<float>(L.noise_sigma * rng.normal_fast());
    }
    out.data[k] = {to_u8(c[0]), to_u8(c[1]), to_u8(c[2])};
  }
  return out;
}

}  // namespace objrecon::synth
