#include "objrecon/fusion/object_motion.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include <Eigen/Geometry>

namespace objrecon::fusion {
namespace {

/// Trilinear D(q) and its gradient (per metre); false where a corner is unobserved or outside.
bool sample_sdf(const SdfGrid& g, float min_weight, const Eigen::Vector3d& q, double& d, Eigen::Vector3d& grad) {
  const Eigen::Vector3d x = (q - g.origin) / g.voxel_size;
  const int i = static_cast<int>(std::floor(x.x())), j = static_cast<int>(std::floor(x.y())),
            k = static_cast<int>(std::floor(x.z()));
  if (i < 0 || j < 0 || k < 0 || i + 1 >= g.nx || j + 1 >= g.ny || k + 1 >= g.nz) return false;
  const double fx = x.x() - i, fy = x.y() - j, fz = x.z() - k;
  double c[2][2][2];
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) {
        const std::size_t id = g.index(i + dx, j + dy, k + dz);
        if (g.weight[id] < min_weight) return false;
        c[dz][dy][dx] = g.sdf[id];
      }
  const double c00 = c[0][0][0] * (1 - fx) + c[0][0][1] * fx, c01 = c[0][1][0] * (1 - fx) + c[0][1][1] * fx;
  const double c10 = c[1][0][0] * (1 - fx) + c[1][0][1] * fx, c11 = c[1][1][0] * (1 - fx) + c[1][1][1] * fx;
  const double c0 = c00 * (1 - fy) + c01 * fy, c1 = c10 * (1 - fy) + c11 * fy;
  d = c0 * (1 - fz) + c1 * fz;
  const double gz = c1 - c0;
  const double gy = (c01 - c00) * (1 - fz) + (c11 - c10) * fz;
  const double gx = ((c[0][0][1] - c[0][0][0]) * (1 - fy) + (c[0][1][1] - c[0][1][0]) * fy) * (1 - fz) +
                    ((c[1][0][1] - c[1][0][0]) * (1 - fy) + (c[1][1][1] - c[1][1][0]) * fy) * fz;
  grad = Eigen::Vector3d(gx, gy, gz) / g.voxel_size;
  return true;
}

Eigen::Isometry3d se3_exp(const Eigen::Matrix<double, 6, 1>& xi) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w = xi.head<3>();
  if (w.norm() > 1e-12) T.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  T.translation() = xi.tail<3>();
  return T;
}

/// Points used: at most `cap`, evenly strided.
std::vector<Eigen::Vector3d> pick(const std::vector<ObjectPoint>& pts, std::size_t cap) {
  const std::size_t step = std::max<std::size_t>(1, (pts.size() + cap - 1) / cap);
  std::vector<Eigen::Vector3d> out;
  out.reserve(pts.size() / step + 1);
  for (std::size_t i = 0; i < pts.size(); i += step) out.push_back(pts[i].p.cast<double>());
  return out;
}

struct FineStats {
  double rmse = 0, inliers = 0;
  bool solved = false;
};

/// Gauss-Newton on r = D(T p), left-multiplied increments (w, v): dr = grad . (w x q + v).
FineStats fine(const std::vector<Eigen::Vector3d>& pts, const SdfGrid& g, double trunc, float min_weight,
               Eigen::Isometry3d& T, const ObjectMotionParams& prm) {
  FineStats st;
  const double use = 0.8 * trunc, inlier = 0.5 * trunc, huber = 0.25 * trunc;
  for (int it = 0; it <= prm.fine_iterations; ++it) {
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
    double sq = 0;
    std::size_t n_in = 0, n_used = 0;
    for (const auto& p : pts) {
      const Eigen::Vector3d q = T * p;
      double d;
      Eigen::Vector3d gr;
      if (!sample_sdf(g, min_weight, q, d, gr) || std::abs(d) > use) continue;
      if (std::abs(d) <= inlier) {
        ++n_in;
        sq += d * d;
      }
      Eigen::Matrix<double, 6, 1> J;
      J.head<3>() = q.cross(gr);
      J.tail<3>() = gr;
      const double w = std::abs(d) <= huber ? 1.0 : huber / std::abs(d);
      H.noalias() += w * J * J.transpose();
      b.noalias() += w * J * d;
      ++n_used;
    }
    st.inliers = static_cast<double>(n_in);
    st.rmse = n_in ? std::sqrt(sq / static_cast<double>(n_in)) : 0;
    if (it == prm.fine_iterations || n_used < prm.min_points) break;
    const double lambda = prm.damping * H.trace() / 6 + 1e-12;
    H.diagonal().array() += lambda;
    const Eigen::Matrix<double, 6, 1> xi = H.ldlt().solve(-b);
    if (!xi.allFinite()) return st;
    T = se3_exp(xi) * T;
    st.solved = true;
    if (xi.norm() < 1e-7) {
      it = prm.fine_iterations - 1;  // converged: one more pass only to count
    }
  }
  return st;
}

/// Point-to-point ICP against the samples (hashed on cells of the gate's size).
void coarse(const std::vector<Eigen::Vector3d>& pts, const std::vector<Eigen::Vector3f>& samples, Eigen::Isometry3d& T,
            const ObjectMotionParams& prm) {
  double gate = prm.coarse_max_distance;
  for (int it = 0; it < prm.coarse_iterations; ++it, gate = std::max(0.004, 0.7 * gate)) {
    auto key = [&](const Eigen::Vector3d& p) {
      auto c = [&](double x) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(x / gate)) + (1 << 20)) & 0x1FFFFF; };
      return (c(p.x()) << 42) | (c(p.y()) << 21) | c(p.z());
    };
    std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells;
    for (std::size_t i = 0; i < samples.size(); ++i) cells[key(samples[i].cast<double>())].push_back(i);
    Eigen::Matrix3Xd A(3, static_cast<Eigen::Index>(pts.size())), B(3, static_cast<Eigen::Index>(pts.size()));
    Eigen::Index n = 0;
    for (const auto& p : pts) {
      const Eigen::Vector3d q = T * p;
      double best = gate * gate;
      const Eigen::Vector3f* nn = nullptr;
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const auto itc = cells.find(key(q + gate * Eigen::Vector3d(dx, dy, dz)));
            if (itc == cells.end()) continue;
            for (std::size_t s : itc->second) {
              const double e = (samples[s].cast<double>() - q).squaredNorm();
              if (e < best) best = e, nn = &samples[s];
            }
          }
      if (!nn) continue;
      A.col(n) = q;
      B.col(n) = nn->cast<double>();
      ++n;
    }
    if (static_cast<std::size_t>(n) < prm.min_points) return;
    const Eigen::Matrix4d S = Eigen::umeyama(A.leftCols(n), B.leftCols(n), false);
    Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
    D.linear() = S.topLeftCorner<3, 3>();
    D.translation() = S.topRightCorner<3, 1>();
    T = D * T;
  }
}

}  // namespace

void ObjectMotionParams::validate() const {
  auto bad = [](const char* m) { throw std::invalid_argument(std::string("ObjectMotionParams: ") + m); };
  if (coarse_iterations < 0) bad("coarse_iterations must be >= 0");
  if (!(coarse_max_distance > 0)) bad("coarse_max_distance must be > 0");
  if (fine_iterations < 1) bad("fine_iterations must be >= 1");
  if (!(damping >= 0)) bad("damping must be >= 0");
  if (!(min_inlier_fraction > 0 && min_inlier_fraction <= 1)) bad("min_inlier_fraction must be in (0, 1]");
  if (!(moving_translation > 0)) bad("moving_translation must be > 0");
  if (!(moving_rotation_deg > 0)) bad("moving_rotation_deg must be > 0");
  if (moving_frames < 1) bad("moving_frames must be >= 1");
  if (!(static_fit_margin >= 0)) bad("static_fit_margin must be >= 0");
}

ObjectMotionResult align_to_model(const std::vector<ObjectPoint>& points, const SdfGrid& grid, double truncation,
                                  const std::vector<Eigen::Vector3f>& samples, const Eigen::Isometry3d& initial,
                                  float min_weight, const ObjectMotionParams& params) {
  params.validate();
  ObjectMotionResult r;
  r.T_obj_cam = initial;
  if (points.size() < params.min_points || grid.size() == 0 || samples.empty()) return r;
  const std::vector<Eigen::Vector3d> pts = pick(points, 1500);
  const double need = params.min_inlier_fraction * static_cast<double>(pts.size());
  Eigen::Isometry3d T = initial;
  FineStats st = fine(pts, grid, truncation, min_weight, T, params);
  if (st.inliers < need && params.coarse_iterations > 0) {
    Eigen::Isometry3d T2 = initial;
    coarse(pick(points, 500), samples, T2, params);
    const FineStats st2 = fine(pts, grid, truncation, min_weight, T2, params);
    if (st2.inliers > st.inliers) st = st2, T = T2;
  }
  r.T_obj_cam = T;
  r.rmse = st.rmse;
  r.inlier_fraction = st.inliers / static_cast<double>(pts.size());
  r.ok = st.solved && st.inliers >= need && st.inliers >= static_cast<double>(params.min_points);
  if (!r.ok) r.T_obj_cam = initial;
  return r;
}

ObjectMotionResult evaluate_pose(const std::vector<ObjectPoint>& points, const SdfGrid& grid, double truncation,
                                 const Eigen::Isometry3d& T_obj_cam, float min_weight,
                                 const ObjectMotionParams& params) {
  params.validate();
  ObjectMotionResult r;
  r.T_obj_cam = T_obj_cam;
  if (points.size() < params.min_points || grid.size() == 0) return r;
  const std::vector<Eigen::Vector3d> pts = pick(points, 1500);
  ObjectMotionParams once = params;
  once.fine_iterations = 0;  // statistics at T only
  Eigen::Isometry3d T = T_obj_cam;
  const FineStats st = fine(pts, grid, truncation, min_weight, T, once);
  r.rmse = st.rmse;
  r.inlier_fraction = st.inliers / static_cast<double>(pts.size());
  r.ok = st.inliers >= params.min_inlier_fraction * static_cast<double>(pts.size()) &&
         st.inliers >= static_cast<double>(params.min_points);
  return r;
}

}  // namespace objrecon::fusion
