// The weight planes of a tile's triangles in SIMD lanes: for each triangle the planes
// q_k = a_k·x + b_k·y + c_k (its edge functions times 1/w_k, in the tile's coordinates)
// scaled so that the largest coefficient is 1, as floats. The same double operations in
// the same order as the scalar reference, triangle_planes_scalar (the kernels' code before
// the lanes took it), compiled without fused multiply-adds, so every plane is bit-identical
// to its on every target (tests/render/planes_simd_test.cpp).
#pragma once

#include <cstddef>

namespace shade {

/// The corners of `count` triangles, structure of arrays: fx[k][i], fy[k][i] the position
/// in pixels weights come from (weight_position in core/render/raster.h) and inv_w[k][i]
/// its 1/w, of corner k of triangle i.
struct PlaneCorners {
    const double* fx[3];
    const double* fy[3];
    const double* inv_w[3];
};

/// Writes triangle i's planes to a[k][i], b[k][i], c[k][i] for i < count, and may write
/// up to a vector's width past count (the arrays must have room). (x0, y0): the tile's corner.
void triangle_planes(const PlaneCorners& corners, std::size_t count, int x0, int y0, float* const (&a)[3],
                     float* const (&b)[3], float* const (&c)[3]);

/// The scalar reference (the kernels' own code path, one triangle at a time).
void triangle_planes_scalar(const PlaneCorners& corners, std::size_t count, int x0, int y0, float* const (&a)[3],
                            float* const (&b)[3], float* const (&c)[3]);

}  // namespace shade
