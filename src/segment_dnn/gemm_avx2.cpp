// Built with -mavx2 -mfma (CMakeLists.txt). Eigen's namespace is renamed in this file only, so
// none of its inline and template functions compiled for AVX2 can be merged by the linker with
// the baseline (SSE2) ones of the other files (which would break CPUs without AVX2).
#define Eigen objrecon_eigen_avx2
#include <Eigen/Core>

#include "gemm.hpp"

namespace objrecon::segment_dnn::detail {

void gemm_avx2(const float* A, const float* B, float* C, int M, int K, int N, int ldc) {
  using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Map<const RowMatrix> a(A, M, K);
  const Eigen::Map<const RowMatrix> b(B, K, N);
  Eigen::Map<RowMatrix, 0, Eigen::OuterStride<>> c(C, M, N, Eigen::OuterStride<>(ldc));
  c.noalias() = a * b;
}

}  // namespace objrecon::segment_dnn::detail
