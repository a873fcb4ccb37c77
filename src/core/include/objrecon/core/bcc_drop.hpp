// BCC-Drop: outlier removal by density peaks on each point's distance to the centroid,
// Eq. (10)-(14) and Algorithm 1 of the paper, plus a density-peak clustering variant.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "objrecon/core/types.hpp"

namespace objrecon {

enum class BccMode {
  Paper,    ///< Algorithm 1 exactly: keep ||p_i - p0|| < lambda ||p_s - p0||, s = argmax delta.
  Cluster,  ///< Clusters of n_i split at gaps wider than g >= d_c; keep the main cluster.
  None,     ///< Keep every point.
};

[[nodiscard]] BccMode parse_bcc_mode(const std::string& s);  ///< "paper|cluster|none"; throws.
[[nodiscard]] std::string to_string(BccMode m);

struct BccDropParams {
  BccMode mode = BccMode::Cluster;
  /// d_c is chosen so that the mean neighbour count is this fraction of m (Eq. 10; the paper
  /// suggests 1-2 %, after its ref. [44]). Dimensionless, in (0, 1).
  double neighbor_fraction = 0.02;
  /// Paper mode: radial factor lambda of Algorithm 1, line 16. Dimensionless, > 0. Measured on
  /// YCB-Video 0000-0002 (README): 1.5 keeps 60-90 % coverage, 2.5 keeps 78-98 % at equal error.
  double lambda = 2.5;
  /// Cluster mode: sorted n_i are split where two neighbours are more than
  /// g = max(gap_min_m, gap_dc_factor * d_c) apart. Metres / dimensionless.
  double gap_min_m = 0.010;
  double gap_dc_factor = 8.0;
  /// Cluster mode: clusters holding at least this fraction of the points are kept besides the
  /// largest one. Dimensionless, in (0, 1].
  double keep_cluster_fraction = 0.25;
  /// Objects with fewer points are kept whole (density estimates need a few points).
  std::size_t min_points = 8;
  void validate() const;  ///< Throws std::invalid_argument.
};

/// Density-peak quantities of Eq. (10)-(11) over the 1D values n_i.
struct DensityPeaks {
  std::vector<std::int32_t> rho;  ///< Eq. (10): #{j != i : |n_i - n_j| < d_c}.
  std::vector<float> delta;       ///< Eq. (11); max_j |n_i - n_j| where no denser point exists.
  std::vector<std::int64_t> higher;  ///< Nearest strictly denser point, or -1.
  std::int64_t s = -1;            ///< argmax delta, lowest index among ties (Algorithm 1).
};

/// The cut-off distance d_c: the K-th smallest of the m(m-1)/2 pairwise distances
/// |n_i - n_j|, K = max(1, round(fraction * m(m-1)/2)). Exact, O(m log m) expected.
/// Returns 0 for m < 2. Distances are single precision (0.1 um at 1 m), which halves the
/// memory traffic; the oracle uses the same values, so the two agree exactly.
[[nodiscard]] float cutoff_distance(const std::vector<float>& n, double fraction);
/// Brute-force oracle of cutoff_distance, O(m^2).
[[nodiscard]] float cutoff_distance_naive(const std::vector<float>& n, double fraction);

/// Eq. (10)-(11) and Algorithm 1 lines 4-14 in O(m log m): sort, two pointers for rho,
/// nearest-greater scans for delta.
[[nodiscard]] DensityPeaks density_peaks(const std::vector<float>& n, float dc);
/// The same by the definitions, O(m^2). Test oracle; results agree exactly.
[[nodiscard]] DensityPeaks density_peaks_naive(const std::vector<float>& n, float dc);

struct BccDropResult {
  std::vector<std::uint8_t> keep;  ///< 1 = in P_in, per input point.
  std::size_t kept = 0;
  double dc = 0;                   ///< Cut-off distance used (metres).
  double radius = 0;               ///< Paper mode: lambda * n_s; cluster mode: max kept n_i.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< p0.
};

/// n_i = ||p_i - p0|| with p0 the centroid (Algorithm 1, line 4).
[[nodiscard]] std::vector<float> centroid_distances(const std::vector<Eigen::Vector3f>& points,
                                                     Eigen::Vector3d* centroid = nullptr);

/// Runs BCC-Drop on one object's points. Params must be valid.
[[nodiscard]] BccDropResult bcc_drop(const std::vector<Eigen::Vector3f>& points,
                                     const BccDropParams& params);

/// Eq. (12)-(14): per-axis min-max normalisation into [0, 1]. An axis of zero extent maps to 0.
[[nodiscard]] std::vector<Eigen::Vector3f> normalize_minmax(const std::vector<Eigen::Vector3f>& points);

}  // namespace objrecon
