#include "objrecon/fusion/icp.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "objrecon/core/camera.hpp"

namespace objrecon::fusion {
namespace {

/// std::floor for values well inside the int range (without SSE4.1 std::floor is a call).
inline int floor_int(float x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<float>(i));
}

/// Half-resolution depth: the mean of the valid pixels of each 2x2 block that lie within
/// `jump` of its first valid one (excluded pixels count as invalid).
DepthImage downsample(const DepthImage& d, double jump) {
  DepthImage out(d.width / 2, d.height / 2, 0.0f);
  for (int v = 0; v < out.height; ++v)
    for (int u = 0; u < out.width; ++u) {
      float ref = 0, sum = 0;
      int n = 0;
      for (int q = 0; q < 4; ++q) {
        const float z = d.at(2 * u + (q & 1), 2 * v + (q >> 1));
        if (z <= 0) continue;
        if (n == 0) ref = z;
        if (std::abs(z - ref) > jump) continue;
        sum += z;
        ++n;
      }
      if (n > 0) out.at(u, v) = sum / static_cast<float>(n);
    }
  return out;
}

/// Edge-preserving 3x3 mean: the valid neighbours within `jump` of the centre.
DepthImage smooth(const DepthImage& d, double jump) {
  DepthImage out(d.width, d.height, 0.0f);
  const auto j = static_cast<float>(jump);
  const auto w = static_cast<std::ptrdiff_t>(d.width);
  for (int v = 0; v < d.height; ++v) {
    const bool inner_row = v > 0 && v + 1 < d.height;
    for (int u = 0; u < d.width; ++u) {
      const float c = d.at(u, v);
      if (c <= 0) continue;
      float sum = 0;
      int n = 0;
      if (inner_row && u > 0 && u + 1 < d.width) {
        const float* r = &d.data[d.index(u, v)];
        for (const std::ptrdiff_t o : {-w - 1, -w, -w + 1, std::ptrdiff_t{-1}, std::ptrdiff_t{0}, std::ptrdiff_t{1}, w - 1, w, w + 1}) {
          const float z = r[o];
          if (z > 0 && std::abs(z - c) <= j) {
            sum += z;
            ++n;
          }
        }
      } else {
        for (int dv = -1; dv <= 1; ++dv)
          for (int du = -1; du <= 1; ++du) {
            if (!d.inside(u + du, v + dv)) continue;
            const float z = d.at(u + du, v + dv);
            if (z > 0 && std::abs(z - c) <= j) {
              sum += z;
              ++n;
            }
          }
      }
      out.at(u, v) = sum / static_cast<float>(n);
    }
  }
  return out;
}

/// Vertices of `d`; normals from the neighbours `r` pixels away on each side.
void vertex_map(const DepthImage& d, const Intrinsics& K, const IcpParams& prm, int r, double scale, VertexMap& m) {
  m.width = d.width;
  m.height = d.height;
  m.K = K;
  m.p.assign(d.size(), Eigen::Vector3f::Zero());
  m.n.assign(d.size(), Eigen::Vector3f::Zero());
  const auto zmin = static_cast<float>(prm.min_depth), zmax = static_cast<float>(prm.max_depth);
  for (int v = 0; v < d.height; ++v) {
    // backproject() per row: y = (v - cy) / fy, x = (u - cx - skew y) / fx.
    const double y = (v - K.cy) / K.fy;
    const double x0 = (-K.cx - K.skew * y) / K.fx, dx = 1.0 / K.fx;
    for (int u = 0; u < d.width; ++u) {
      const float z = d.at(u, v);
      if (z < zmin || z > zmax) continue;
      m.p[d.index(u, v)] = Eigen::Vector3f(static_cast<float>((x0 + u * dx) * z), static_cast<float>(y * z), z);
    }
  }
  const auto jump = static_cast<float>(prm.depth_jump * scale);  // per pixel of this level
  const auto rs = static_cast<std::size_t>(r), row = static_cast<std::size_t>(d.width) * rs;
  for (int v = r; v + r < d.height; ++v)
    for (int u = r; u + r < d.width; ++u) {
      const std::size_t c = d.index(u, v);
      const Eigen::Vector3f& p = m.p[c];
      if (p.z() <= 0) continue;
      const Eigen::Vector3f &lf = m.p[c - rs], &rt = m.p[c + rs];
      const Eigen::Vector3f &t = m.p[c - row], &b = m.p[c + row];
      if (lf.z() <= 0 || rt.z() <= 0 || t.z() <= 0 || b.z() <= 0) continue;
      if (std::abs(lf.z() - rt.z()) > jump * static_cast<float>(r) || std::abs(t.z() - b.z()) > jump * static_cast<float>(r)) continue;
      Eigen::Vector3f n = (rt - lf).cross(b - t);
      const float n2 = n.squaredNorm();
      if (!(n2 >= 1e-24f)) continue;
      n *= 1.0f / std::sqrt(n2);
      if (n.dot(p) > 0) n = -n;  // towards the camera
      m.n[c] = n;
    }
}

}  // namespace

void IcpParams::validate() const {
  auto bad = [](const char* m) { throw std::invalid_argument(std::string("IcpParams: ") + m); };
  if (levels < 1) bad("levels must be >= 1");
  if (iterations.size() != static_cast<std::size_t>(levels)) bad("iterations needs one entry per level");
  for (int it : iterations)
    if (it < 0) bad("iterations must be >= 0");
  if (!(max_distance > 0) || !(min_distance > 0)) bad("max_distance and min_distance must be > 0");
  if (!(max_normal_deg > 0 && max_normal_deg <= 90)) bad("max_normal_deg must be in (0, 90]");
  if (!(min_depth > 0 && max_depth > min_depth)) bad("need 0 < min_depth < max_depth");
  if (!(depth_jump > 0)) bad("depth_jump must be > 0");
  if (!(max_pair_distance > 0)) bad("max_pair_distance must be > 0");
  if (fine_stride < 1) bad("fine_stride must be >= 1");
  if (!(min_update >= 0)) bad("min_update must be >= 0");
}

void make_pyramid(const DepthImage& depth, const Intrinsics& K, const LabelImage* exclude, const IcpParams& params,
                  std::vector<VertexMap>& pyr) {
  params.validate();
  if (exclude && !exclude->same_size(depth)) throw std::invalid_argument("make_pyramid: exclusion mask size differs from depth");
  DepthImage d = depth;
  if (exclude)
    for (std::size_t i = 0; i < d.size(); ++i)
      if (exclude->data[i] != 0) d.data[i] = 0;
  d = smooth(d, params.depth_jump);
  pyr.resize(static_cast<std::size_t>(params.levels));
  Intrinsics k = K;
  for (int l = 0; l < params.levels; ++l) {
    vertex_map(d, k, params, l == 0 ? 2 : 1, std::ldexp(1.0, l), pyr[static_cast<std::size_t>(l)]);
    if (l + 1 == params.levels) break;
    d = downsample(d, params.depth_jump * std::ldexp(1.0, l + 1));
    // Pixel centres: level-l pixel u covers fine pixels 2u, 2u+1, centred at 2u + 0.5.
    k.fx *= 0.5;
    k.fy *= 0.5;
    k.skew *= 0.5;
    k.cx = (k.cx - 0.5) * 0.5;
    k.cy = (k.cy - 0.5) * 0.5;
  }
}

std::vector<VertexMap> make_pyramid(const DepthImage& depth, const Intrinsics& K, const LabelImage* exclude,
                                    const IcpParams& params) {
  std::vector<VertexMap> pyr;
  make_pyramid(depth, K, exclude, params, pyr);
  return pyr;
}

IcpResult align(const std::vector<VertexMap>& ref, const std::vector<VertexMap>& cur, const Eigen::Isometry3d& initial,
                const IcpParams& params) {
  params.validate();
  if (ref.size() != cur.size() || ref.empty()) throw std::invalid_argument("align: pyramids differ in depth");
  IcpResult res;
  res.T_ref_cur = initial;
  const float cos_max = static_cast<float>(std::cos(params.max_normal_deg * M_PI / 180.0));
  const auto max_pair2 = static_cast<float>(params.max_pair_distance * params.max_pair_distance);
  std::vector<std::uint32_t> valid_px;  // pixels of the current level with a normal
  for (int l = static_cast<int>(ref.size()) - 1; l >= 0; --l) {
    const VertexMap &R = ref[static_cast<std::size_t>(l)], &C = cur[static_cast<std::size_t>(l)];
    const double gate = std::max(params.min_distance, params.max_distance / std::pow(2.0, (static_cast<int>(ref.size()) - 1 - l)));
    const auto gatef = static_cast<float>(gate);
    valid_px.clear();
    const int stride = l == 0 ? params.fine_stride : 1;
    for (int v = 0; v < C.height; v += stride)
      for (int u = 0; u < C.width; u += stride) {
        const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(C.width) + static_cast<std::size_t>(u);
        if (C.n[i].squaredNorm() != 0) valid_px.push_back(static_cast<std::uint32_t>(i));
      }
    const std::size_t valid = valid_px.size();
    const auto fx = static_cast<float>(R.K.fx), fy = static_cast<float>(R.K.fy), cx = static_cast<float>(R.K.cx),
               cy = static_cast<float>(R.K.cy), sk = static_cast<float>(R.K.skew);
    for (int it = 0; it < params.iterations[static_cast<std::size_t>(l)]; ++it) {
      // Normal equations: upper triangle of J J^T and J r, summed per chunk in float and
      // across chunks in double.
      Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
      std::size_t pairs = 0;
      double sq = 0;
      const Eigen::Matrix3f Rm = res.T_ref_cur.linear().cast<float>();
      const Eigen::Vector3f tm = res.T_ref_cur.translation().cast<float>();
      constexpr std::size_t kChunk = 512;
      for (std::size_t c0 = 0; c0 < valid_px.size(); c0 += kChunk) {
        float acc[27] = {};
        float sqc = 0;
        const std::size_t c1 = std::min(valid_px.size(), c0 + kChunk);
        for (std::size_t t = c0; t < c1; ++t) {
          const std::size_t i = valid_px[t];
          const Eigen::Vector3f q = Rm * C.p[i] + tm;
          if (q.z() <= 0) continue;
          const float iz = 1.0f / q.z();
          const float x = fx * q.x() * iz + sk * q.y() * iz + cx, y = fy * q.y() * iz + cy;
          if (!(std::abs(x) < 1e9f && std::abs(y) < 1e9f)) continue;
          const int u = floor_int(x + 0.5f), v = floor_int(y + 0.5f);
          if (u < 0 || v < 0 || u >= R.width || v >= R.height) continue;
          const std::size_t j = static_cast<std::size_t>(v) * static_cast<std::size_t>(R.width) + static_cast<std::size_t>(u);
          const Eigen::Vector3f& nr = R.n[j];
          if (nr.squaredNorm() == 0) continue;
          const Eigen::Vector3f diff = q - R.p[j];
          const float r = nr.dot(diff);
          // Projective pairs on surfaces seen at a grazing angle lie far apart along the
          // surface even when aligned, so the gate is on the point-to-plane distance.
          if (std::abs(r) > gatef || diff.squaredNorm() > max_pair2 || nr.dot(Rm * C.n[i]) < cos_max) continue;
          float J[6];
          J[0] = nr.x();
          J[1] = nr.y();
          J[2] = nr.z();
          const Eigen::Vector3f qn = q.cross(nr);
          J[3] = qn.x();
          J[4] = qn.y();
          J[5] = qn.z();
          int e = 0;
          for (int a = 0; a < 6; ++a)
            for (int c = a; c < 6; ++c) acc[e++] += J[a] * J[c];
          for (int a = 0; a < 6; ++a) acc[21 + a] += J[a] * r;
          sqc += r * r;
          ++pairs;
        }
        int e = 0;
        for (int a = 0; a < 6; ++a)
          for (int c = a; c < 6; ++c) A(a, c) += acc[e++];
        for (int a = 0; a < 6; ++a) b(a) += acc[21 + a];
        sq += sqc;
      }
      A.triangularView<Eigen::StrictlyLower>() = A.transpose().triangularView<Eigen::StrictlyLower>();
      if (pairs < params.min_pairs) break;
      Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(A);
      if (ldlt.info() != Eigen::Success) break;
      const Eigen::Matrix<double, 6, 1> x = ldlt.solve(-b);
      if (!x.allFinite()) break;
      // Left update by the small motion x = (translation, rotation vector).
      Eigen::Isometry3d dT = Eigen::Isometry3d::Identity();
      const double angle = x.tail<3>().norm();
      if (angle > 0) dT.linear() = Eigen::AngleAxisd(angle, x.tail<3>() / angle).toRotationMatrix();
      dT.translation() = x.head<3>();
      res.T_ref_cur = dT * res.T_ref_cur;
      res.pairs = pairs;
      res.rmse = std::sqrt(sq / static_cast<double>(pairs));
      res.valid_fraction = valid ? static_cast<double>(pairs) / static_cast<double>(valid) : 0.0;
      res.ok = true;
      if (x.head<3>().norm() < params.min_update && angle < params.min_update) break;
    }
  }
  return res;
}

}  // namespace objrecon::fusion
