#include "objrecon/synth/resting_poses.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace objrecon::synth {
namespace {

double cross2(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

/// Closest point to p on the boundary of a convex polygon (or point / segment).
Eigen::Vector2d closest_on_boundary(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p) {
  if (hull.size() == 1) return hull[0];
  Eigen::Vector2d best = hull[0];
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % hull.size()];
    const Eigen::Vector2d ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const Eigen::Vector2d q = a + t * ab;
    const double d = (p - q).squaredNorm();
    if (d < best_d) best_d = d, best = q;
  }
  return best;
}

/// Two unit vectors completing d to a right-handed orthonormal frame.
void plane_basis(const Eigen::Vector3d& d, Eigen::Vector3d& e1, Eigen::Vector3d& e2) {
  const Eigen::Vector3d a = std::abs(d.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  e1 = d.cross(a).normalized();
  e2 = d.cross(e1);
}

/// The table touching the mesh from below along d: support height s = max d.v, the contact
/// points (within tolerance), their 2D hull in the (e1, e2) basis of the plane.
struct Contact {
  double s = 0;
  Eigen::Vector3d e1, e2;
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> hull;
};

Contact contact(const std::vector<Eigen::Vector3d>& P, const Eigen::Vector3d& d, double tol) {
  Contact c;
  c.s = -std::numeric_limits<double>::infinity();
  for (const auto& v : P) c.s = std::max(c.s, d.dot(v));
  plane_basis(d, c.e1, c.e2);
  std::vector<Eigen::Vector2d> flat;
  for (const auto& v : P) {
    if (c.s - d.dot(v) <= tol) {
      c.points.push_back(v);
      flat.emplace_back(c.e1.dot(v), c.e2.dot(v));
    }
  }
  c.hull = convex_hull_2d(std::move(flat));
  return c;
}

bool stable(const Contact& c, const Eigen::Vector3d& com, double margin) {
  return c.hull.size() >= 3 && inside_distance(c.hull, {c.e1.dot(com), c.e2.dot(com)}) >= margin;
}

/// The normal of the least-squares plane through the contact points, oriented along d.
Eigen::Vector3d fitted_normal(const Contact& c, const Eigen::Vector3d& d) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : c.points) mean += p;
  mean /= static_cast<double>(c.points.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : c.points) C += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  Eigen::Vector3d n = es.eigenvectors().col(0);  // smallest eigenvalue first
  return n.dot(d) < 0 ? Eigen::Vector3d(-n) : n;
}

/// Settles one drop with initial down direction d; false when it does not settle.
bool settle(const std::vector<Eigen::Vector3d>& P, const Eigen::Vector3d& com, const RestingPoseParams& prm,
            Eigen::Vector3d& d) {
  for (int step = 0; step < prm.max_steps; ++step) {
    const Contact c = contact(P, d, prm.contact_tol_m);
    if (stable(c, com, prm.margin_m)) {
      // The contacts lie within the tolerance of the table; lay it flat on their plane
      // (exactly on a planar face) when that stays stable.
      const Eigen::Vector3d n = fitted_normal(c, d);
      if (n.dot(d) > std::cos(0.05) && stable(contact(P, n, prm.contact_tol_m), com, prm.margin_m)) d = n;
      return true;
    }
    // Pivot about the point of the contact set nearest the centre of mass, towards it.
    const Eigen::Vector2d c2(c.e1.dot(com), c.e2.dot(com));
    const Eigen::Vector2d x = closest_on_boundary(c.hull, c2);
    Eigen::Vector2d dir2 = c2 - x;
    if (dir2.norm() < 1e-12) dir2 = Eigen::Vector2d::UnitX();  // balanced on the edge: tip either way
    dir2.normalize();
    const Eigen::Vector3d e = dir2.x() * c.e1 + dir2.y() * c.e2;
    const Eigen::Vector3d p = c.s * d + x.x() * c.e1 + x.y() * c.e2;
    // Rotating d towards e by phi lowers the points beyond the pivot; the first to reach the
    // table is the one with the smallest tan(phi) = height / distance beyond the pivot.
    double best = std::numeric_limits<double>::infinity();
    for (const auto& v : P) {
      const double b = (v - p).dot(e);
      if (b <= 1e-9) continue;
      best = std::min(best, std::max(0.0, c.s - d.dot(v)) / b);
    }
    if (!std::isfinite(best)) return false;
    const double phi = std::max(std::atan(best), 1e-6);
    d = (std::cos(phi) * d + std::sin(phi) * e).normalized();
  }
  return false;
}

}  // namespace

void RestingPoseParams::validate() const {
  if (drops < 1) throw std::invalid_argument("RestingPoseParams: drops must be >= 1");
  if (!(contact_tol_m > 0) || !std::isfinite(contact_tol_m)) {
    throw std::invalid_argument("RestingPoseParams: contact_tol_m must be > 0 metres");
  }
  if (!(margin_m >= 0) || !std::isfinite(margin_m)) {
    throw std::invalid_argument("RestingPoseParams: margin_m must be >= 0 metres");
  }
  if (max_steps < 1) throw std::invalid_argument("RestingPoseParams: max_steps must be >= 1");
}

Eigen::Vector3d centre_of_mass(const TriangleMesh& mesh) {
  if (mesh.faces.empty()) throw std::invalid_argument("centre_of_mass: mesh has no faces");
  // Signed tetrahedra against a reference point inside the bounding box (better conditioned).
  Eigen::Vector3d lo = mesh.vertices.front().cast<double>(), hi = lo;
  for (const auto& v : mesh.vertices) lo = lo.cwiseMin(v.cast<double>()), hi = hi.cwiseMax(v.cast<double>());
  const Eigen::Vector3d o = 0.5 * (lo + hi);
  double vol = 0, area = 0;
  Eigen::Vector3d m = Eigen::Vector3d::Zero(), ma = Eigen::Vector3d::Zero();
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>() - o, b = mesh.vertices[f[1]].cast<double>() - o,
                          c = mesh.vertices[f[2]].cast<double>() - o;
    const double v6 = a.dot(b.cross(c));
    vol += v6;
    m += v6 * (a + b + c) / 4.0;
    const double ar = 0.5 * (b - a).cross(c - a).norm();
    area += ar;
    ma += ar * (a + b + c) / 3.0;
  }
  const double extent = (hi - lo).norm();
  if (std::abs(vol) / 6.0 > 1e-6 * extent * extent * extent) return o + m / vol;
  if (area > 0) return o + ma / area;
  return o;
}

std::vector<Eigen::Vector2d> convex_hull_2d(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  std::vector<Eigen::Vector2d> h(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {  // lower hull
    while (k >= 2 && cross2(h[k - 2], h[k - 1], p) <= 0) --k;
    h[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {  // upper hull
    while (k >= t && cross2(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  return h;
}

double inside_distance(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p) {
  if (hull.empty()) return -std::numeric_limits<double>::infinity();
  if (hull.size() < 3) return -(p - closest_on_boundary(hull, p)).norm();
  double inside = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % hull.size()];
    inside = std::min(inside, cross2(a, b, p) / (b - a).norm());  // distance left of edge a->b
  }
  if (inside >= 0) return inside;
  return -(p - closest_on_boundary(hull, p)).norm();
}

std::vector<Eigen::Vector2d> support_polygon(const TriangleMesh& mesh, const Eigen::Matrix3d& R, double contact_tol_m) {
  double zmin = std::numeric_limits<double>::infinity();
  for (const auto& v : mesh.vertices) zmin = std::min(zmin, (R * v.cast<double>()).z());
  std::vector<Eigen::Vector2d> c;
  for (const auto& v : mesh.vertices) {
    const Eigen::Vector3d q = R * v.cast<double>();
    if (q.z() - zmin <= contact_tol_m) c.push_back(q.head<2>());
  }
  return convex_hull_2d(std::move(c));
}

std::vector<RestingPose> resting_poses(const TriangleMesh& mesh, const RestingPoseParams& params) {
  params.validate();
  const Eigen::Vector3d com = centre_of_mass(mesh);
  std::vector<Eigen::Vector3d> P;
  P.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) P.push_back(v.cast<double>());
  const double golden = 3.14159265358979323846 * (3.0 - std::sqrt(5.0));
  std::vector<RestingPose> out;
  for (int i = 0; i < params.drops; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / params.drops, r = std::sqrt(std::max(0.0, 1.0 - z * z));
    Eigen::Vector3d d(r * std::cos(golden * i), r * std::sin(golden * i), z);
    if (!settle(P, com, params, d)) continue;
    RestingPose rp;
    rp.down = d;
    rp.R = Eigen::Quaterniond::FromTwoVectors(d, -Eigen::Vector3d::UnitZ()).toRotationMatrix();
    out.push_back(rp);
  }
  return out;
}

}  // namespace objrecon::synth
