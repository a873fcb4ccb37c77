#include "objrecon/segment/geometric.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "grid_labels.hpp"
#include "parallel.hpp"
#include "workspace.hpp"

namespace objrecon::segment {

using detail::CellClass;

void GeometricParams::validate() const {
  cloud.validate();
  plane.validate();
  auto bad = [](const char* what) { throw std::invalid_argument(std::string("GeometricParams: ") + what); };
  if (!(crease_deg > 0.0 && crease_deg < 180.0)) bad("crease_deg must be in (0, 180)");
  if (crease_reach < 1 || crease_reach > 16) bad("crease_reach must be in 1..16");
  if (!(veil_deg > 0.0 && veil_deg <= 90.0)) bad("veil_deg must be in (0, 90]");
  if (!(colour_edge > 0.0)) bad("colour_edge must be > 0");
  if (!(colour_intensity_weight >= 0.0)) bad("colour_intensity_weight must be >= 0");
  if (!(colour_weight >= 0.0)) bad("colour_weight must be >= 0");
  if (!(seed_level > 0.0)) bad("seed_level must be > 0");
  if (!(merge_level >= seed_level)) bad("merge_level must be >= seed_level");
  if (min_seed_cells < 1) bad("min_seed_cells must be >= 1");
  if (!(cavity_max_plane_contact >= 0.0 && cavity_max_plane_contact <= 1.0)) bad("cavity_max_plane_contact must be in [0, 1]");
  if (!(cavity_rim_tol >= 0.0)) bad("cavity_rim_tol must be >= 0");
  if (!(cavity_min_rim_ratio >= 0.0)) bad("cavity_min_rim_ratio must be >= 0");
  if (!(table_tol_abs >= 0.0) || !(table_tol_quad >= 0.0) || table_tol_abs + table_tol_quad <= 0.0) {
    bad("table_tol_abs and table_tol_quad must be >= 0, not both 0");
  }
  if (table_window < 1) bad("table_window must be >= 1");
  if (invalid_reach < 0) bad("invalid_reach must be >= 0");
  if (!(max_base_height >= 0.0)) bad("max_base_height must be >= 0");
  if (!(max_height > 0.0)) bad("max_height must be > 0");
  if (!(min_inside_fraction >= 0.0 && min_inside_fraction <= 1.0)) bad("min_inside_fraction must be in [0, 1]");
  if (!(hull_margin >= 0.0)) bad("hull_margin must be >= 0");
  if (!(occluded_support_reach >= 0.0)) bad("occluded_support_reach must be >= 0");
  if (!(occluded_base_tol >= 0.0)) bad("occluded_base_tol must be >= 0");
  if (min_pixels < 1) bad("min_pixels must be >= 1");
  if (!(min_pixels_depth > 0.0)) bad("min_pixels_depth must be > 0");
  if (min_pixels_far < 1 || min_pixels_far > min_pixels) bad("min_pixels_far must be in 1..min_pixels");
  supports.validate();
  if (!(span_tol >= 0.0)) bad("span_tol must be >= 0");
  if (!(span_margin >= 0.0)) bad("span_margin must be >= 0");
  if (!(sparse_min_length > 0.0 && sparse_fill >= 0.0)) bad("sparse_min_length must be > 0, sparse_fill >= 0");
  if (!(strip_width >= 0.0)) bad("strip_width must be >= 0");
  if (!std::isfinite(min_top)) bad("min_top must be finite");
  if (!(hidden_floor_band >= 0.0)) bad("hidden_floor_band must be >= 0");
  if (hidden_reach < 1 || hidden_reach > 16) bad("hidden_reach must be in 1..16");
  if (!(hidden_free_fraction >= 0.0 && hidden_free_fraction <= 1.0)) bad("hidden_free_fraction must be in [0, 1]");
  if (!(thin_min_height > 0.0)) bad("thin_min_height must be > 0");
  if (!(thin_ratio > 1.0)) bad("thin_ratio must be > 1");
  if (!(max_area > 0.0)) bad("max_area must be > 0");
  if (!(floor_tol >= 0.0)) bad("floor_tol must be >= 0");
  if (!(support_hole_min_area >= 0.0)) bad("support_hole_min_area must be >= 0 (infinite: off)");
  if (!(max_depth_step > 0.0)) bad("max_depth_step must be > 0 (infinite: off)");
  if (!(star_max_height >= 0.0 && star_min_length > 0.0)) bad("star_max_height must be >= 0, star_min_length > 0");
  if (!(bar_min_lift >= 0.0 && bar_max_height >= 0.0 && bar_max_width >= 0.0 && bar_min_length >= 0.0)) bad("bar_* must be >= 0");
  if (!(planar_rms >= 0.0)) bad("planar_rms must be >= 0");
  if (!(planar_rms_quad >= 0.0)) bad("planar_rms_quad must be >= 0");
  if (!(planar_area > 0.0)) bad("planar_area must be > 0");
  if (!(planar_length > 0.0)) bad("planar_length must be > 0");
  if (threads < 1) bad("threads must be >= 1");
}

double GeometricParams::min_pixels_at(double z) const {
  const double n = static_cast<double>(min_pixels);
  if (!(z > min_pixels_depth)) return n;
  const double r = min_pixels_depth / z;
  return std::max(static_cast<double>(min_pixels_far), n * r * r);
}

GeometricSegmenter::GeometricSegmenter(GeometricParams params) : params_(std::move(params)) { params_.validate(); }

namespace {

// acos in degrees to about 0.005 degrees (Abramowitz & Stegun 4.4.45).
float acos_deg(float x) {
  const float a = std::min(1.0f, std::abs(x));
  const float r = std::sqrt(1.0f - a) * (1.5707288f + a * (-0.2121144f + a * (0.0742610f - 0.0187293f * a)));
  return (x >= 0.0f ? r : 3.14159265f - r) * 57.29578f;
}

// Cosine of the angle between the normals of cells a and b when the surface between them is
// concave (a valley: moving from a to b turns the normal against the motion); 1 otherwise.
float concave_cos(const OrganizedCloud& c, std::size_t a, std::size_t b) {
  const Eigen::Vector3f &na = c.normals[a], &nb = c.normals[b];
  if (na.z() == 0.0f || nb.z() == 0.0f) return 1.0f;
  if ((nb - na).dot(c.points[b] - c.points[a]) >= 0.0f) return 1.0f;
  return na.dot(nb);
}

// Cells: invalid, plane, or object (ws.cls); object cells get their boundary strength B
// (ws.strength); ws.colour: the smoothed opponent colour per cell.
void classify(const OrganizedCloud& c, const detail::Table& table, const GeometricParams& p, detail::Workspace& ws) {
  detail::Workspace& out = ws;
  out.cls.assign(c.size(), CellClass::Invalid);
  out.strength.assign(c.size(), 0.0f);
  const float cos_veil = static_cast<float>(std::cos(p.veil_deg * M_PI / 180.0));
  const float jump = p.cloud.depth_jump_at_1m * static_cast<float>(p.crease_reach);
  const int r = p.crease_reach;
  const auto inv_crease = static_cast<float>(1.0 / p.crease_deg);
  const auto inv_colour = static_cast<float>(1.0 / p.colour_edge);
  const auto wc = static_cast<float>(p.colour_weight);
  const auto wi = static_cast<float>(p.colour_intensity_weight);
  auto opp = [wi](const Eigen::Vector3f& x) {
    return Eigen::Vector3f((x.x() - x.y()) * 0.70711f, (x.x() + x.y() - 2.0f * x.z()) * 0.40825f,
                           wi * (x.x() + x.y() + x.z()) * 0.57735f);
  };
  // Opponent colours, 3x3 box-filtered against sensor noise.
  std::vector<Eigen::Vector3f>& col = out.colour;
  col.resize(c.size());
  std::vector<Eigen::Vector3f>& tmp = ws.colour_tmp;
  tmp.resize(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) col[i] = opp(c.colors[i]);
  for (int v = 0; v < c.height; ++v) {
    const std::size_t row = c.index(0, v);
    for (int u = 0; u < c.width; ++u) {
      const int a = std::max(0, u - 1), b = std::min(c.width - 1, u + 1);
      Eigen::Vector3f s = col[row + static_cast<std::size_t>(a)] + col[row + static_cast<std::size_t>(b)];
      if (b - a == 2) s += col[row + static_cast<std::size_t>(u)];
      tmp[row + static_cast<std::size_t>(u)] = s / static_cast<float>(b - a + 1);
    }
  }
  const auto cw = static_cast<std::size_t>(c.width);
  for (int v = 0; v < c.height; ++v) {
    const int a = std::max(0, v - 1), b = std::min(c.height - 1, v + 1);
    const float inv_n = 1.0f / static_cast<float>(b - a + 1);
    const std::size_t ra = c.index(0, a), rb = c.index(0, b), rv = c.index(0, v);
    for (std::size_t u = 0; u < cw; ++u) {
      Eigen::Vector3f s = tmp[ra + u] + tmp[rb + u];
      if (b - a == 2) s += tmp[rv + u];
      col[rv + u] = s * inv_n;
    }
  }
  detail::parallel_rows(c.height, p.threads, [&](int b, int e) {
    for (int v = b; v < e; ++v) {
      for (int u = 0; u < c.width; ++u) {
        const std::size_t i = c.index(u, v);
        if (!c.valid(i)) continue;
        const Eigen::Vector3f& x = c.points[i];
        if (table.found() && (table.wall[i] || table.height[i] < p.table_tol_abs + p.table_tol_quad * x.z() * x.z())) {
          out.cls[i] = CellClass::Plane;
          continue;
        }
        out.cls[i] = CellClass::Object;
        if (!c.has_normal(i) || -c.normals[i].dot(x.normalized()) < cos_veil) {
          out.strength[i] = 2.0f;
          continue;
        }
        // Usable partner cell: valid and on the same surface as x.
        auto cell = [&](int uu, int vv, std::size_t& j) {
          if (uu < 0 || vv < 0 || uu >= c.width || vv >= c.height) return false;
          j = c.index(uu, vv);
          return c.valid(j) && depth_continuous(c.points[j].z(), x.z(), jump);
        };
        float cos_crease = 1.0f, colour = 0.0f;
        std::size_t ja = 0, jb = 0;
        if (cell(u - r, v, ja) && cell(u + r, v, jb)) cos_crease = std::min(cos_crease, concave_cos(c, ja, jb));
        if (cell(u, v - r, ja) && cell(u, v + r, jb)) cos_crease = std::min(cos_crease, concave_cos(c, ja, jb));
        const float crease = cos_crease < 1.0f ? acos_deg(cos_crease) : 0.0f;
        if (cell(u - 1, v, ja) && cell(u + 1, v, jb)) colour = std::max(colour, (col[jb] - col[ja]).norm());
        if (cell(u, v - 1, ja) && cell(u, v + 1, jb)) colour = std::max(colour, (col[jb] - col[ja]).norm());
        out.strength[i] = crease * inv_crease + wc * std::min(1.0f, colour * inv_colour);
      }
    }
  });
}

}  // namespace

GeometricWorkspace::GeometricWorkspace() : ws_(std::make_unique<detail::Workspace>()) {}
GeometricWorkspace::~GeometricWorkspace() = default;

std::unique_ptr<SegmenterWorkspace> GeometricSegmenter::make_workspace() const {
  return std::make_unique<GeometricWorkspace>();
}

void GeometricSegmenter::run(const Frame& frame, detail::Workspace& ws) const {
  const GeometricParams& p = params_;
  detail::make_organized_cloud_into(frame, p.cloud, p.threads, ws.cloud, ws.cloud_scratch);
  const OrganizedCloud& c = ws.cloud;
  detail::index_normal_cells(c, ws.normal_cells);
  detail::fit_support_plane_into(c, ws.normal_cells, p.plane, nullptr, ws.primary, ws.plane_scratch);
  const double cell_angle = static_cast<double>(c.step) / frame.intrinsics.fx;
  detail::find_supports_into(c, ws.normal_cells, p.plane, p.supports, ws.primary, cell_angle, frame.gravity, ws.supports,
                             ws.support_scratch, ws.plane_scratch);
  detail::make_table_into(c, ws.supports, cell_angle, p, ws.table, ws.table_scratch);
  const detail::Table& table = ws.table;
  classify(c, table, p, ws);
  detail::watershed_regions(c, ws.cls, ws.strength, p, ws);
  detail::merge_regions(c, ws.cls, ws.strength, p, ws.labels, ws);
  detail::filter_components(c, table, p, ws.labels, ws);
  detail::merge_occluded(c, ws.cls, table, p, ws.labels, ws);
  detail::claim_invalid(c, ws.cls, ws.colour, p, ws.labels, ws);
  detail::fill_holes(c, ws.cls, p.cloud.depth_jump_at_1m, p.support_hole_min_area, cell_angle, ws.labels, ws);
}

void GeometricSegmenter::segment_into(const Frame& frame, SegmenterWorkspace* workspace, std::vector<Instance>& out) const {
  GeometricWorkspace local;
  GeometricWorkspace* gw = &local;
  if (workspace) {
    gw = dynamic_cast<GeometricWorkspace*>(workspace);
    if (!gw) throw std::invalid_argument("GeometricSegmenter::segment_into: the workspace is not a GeometricWorkspace");
  }
  detail::Workspace& ws = *gw->ws_;
  run(frame, ws);
  detail::full_resolution_instances(frame, ws.cloud, ws.table, params_, ws.labels, ws, out);
}

std::vector<Instance> GeometricSegmenter::segment(const Frame& frame) const {
  std::vector<Instance> out;
  segment_into(frame, nullptr, out);
  return out;
}

GeometricResult GeometricSegmenter::segment_detailed(const Frame& frame) const {
  GeometricWorkspace gw;
  detail::Workspace& ws = *gw.ws_;
  run(frame, ws);
  GeometricResult res;
  detail::full_resolution_instances(frame, ws.cloud, ws.table, params_, ws.labels, ws, res.instances);
  res.plane = std::move(ws.primary);
  res.cloud = std::move(ws.cloud);
  res.cell_class.resize(ws.cls.size());
  std::transform(ws.cls.begin(), ws.cls.end(), res.cell_class.begin(),
                 [](CellClass x) { return static_cast<std::uint8_t>(x); });
  res.cell_strength = std::move(ws.strength);
  res.cell_component = std::move(ws.labels.id);
  res.supports = std::move(ws.supports);
  return res;
}

}  // namespace objrecon::segment
