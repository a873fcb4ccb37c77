// Internal: single-precision GEMM for the DCN layer, Eigen, with an AVX2+FMA build of the same
// code chosen at run time on CPUs that have it (the project's baseline build is SSE2).
#pragma once

namespace objrecon::segment_dnn::detail {

/// C = A * B, all row-major: A is M x K (lda = K), B is K x N (ldb = N), C is M x N with row stride ldc.
void gemm(const float* A, const float* B, float* C, int M, int K, int N, int ldc);

/// The same in the AVX2 + FMA build (gemm_avx2.cpp); only call when the CPU has both.
void gemm_avx2(const float* A, const float* B, float* C, int M, int K, int N, int ldc);

/// True when gemm() uses the AVX2 + FMA build.
[[nodiscard]] bool gemm_uses_avx2();

}  // namespace objrecon::segment_dnn::detail
