#pragma once

#include <rangemap/observation/DepthProjection.h>

#include <cstddef>

namespace rangemap::detail {

/// Inputs of the LUT projection kernels: a row-major range image, the LUT's three direction
/// planes (kx null when every kx is 1, as in depth mode), optionally the separable form of ky and
/// kz (one value per column and per row; then the planes are not read), and an optional
/// transform given as a row-major 3×3 rotation R and a translation t (both null for sensor-frame
/// output).
struct LutKernelInput {
  const float* range;
  int width, height;
  const float *kx, *ky, *kz;
  const float *ky_col, *kz_row;
  const float* R;
  const float* t;
};

/// Portable kernel.
std::size_t projectLutScalar(const LutKernelInput& in, const PointArrays& out);
/// AVX-512 kernel (16 pixels a step, left-packed with compress); the same arithmetic in the same
/// order as the scalar kernel, so both give bit-identical points. Runs only at KernelLevel::avx512.
std::size_t projectLutAvx512(const LutKernelInput& in, const PointArrays& out);

}  // namespace rangemap::detail
