#include "gemm.hpp"

#include <Eigen/Core>

namespace objrecon::segment_dnn::detail {

namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

void gemm_baseline(const float* A, const float* B, float* C, int M, int K, int N, int ldc) {
  const Eigen::Map<const RowMatrix> a(A, M, K);
  const Eigen::Map<const RowMatrix> b(B, K, N);
  Eigen::Map<RowMatrix, 0, Eigen::OuterStride<>> c(C, M, N, Eigen::OuterStride<>(ldc));
  c.noalias() = a * b;
}

}  // namespace

bool gemm_uses_avx2() {
#ifdef OBJRECON_HAVE_AVX2_GEMM
  // Immutable after its first (thread-safe) initialisation.
  static const bool yes = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return yes;
#else
  return false;
#endif
}

void gemm(const float* A, const float* B, float* C, int M, int K, int N, int ldc) {
#ifdef OBJRECON_HAVE_AVX2_GEMM
  if (gemm_uses_avx2()) {
    gemm_avx2(A, B, C, M, K, N, ldc);
    return;
  }
#endif
  gemm_baseline(A, B, C, M, K, N, ldc);
}

}  // namespace objrecon::segment_dnn::detail
