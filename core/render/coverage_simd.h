// Coverage and the depth test of opaque triangles in SIMD lanes: the fast path of
// core/render/visibility.cpp's scalar loop (which stays the reference) for one sample per
// pixel. Edge functions are the same exact integers and depths the same doubles,
// computed in the same order, so the owners and depths it writes are bit-identical
// to the scalar loop's on every target (tests/render/coverage_simd_test.cpp).
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/render/raster.h"

namespace shade {

/// A run of consecutive opaque (not MASK) triangles of a tile's list.
struct OpaqueRun {
    const TriangleRecord* triangles = nullptr;
    const ScreenVertex* vertices = nullptr;
    const std::uint32_t* list = nullptr;  ///< indices into `triangles`, in submission order
    std::size_t count = 0;
    /// Per-vertex data the next stage reads for the triangles seen (the frame's
    /// Varyings), fetched into the cache along with their vertices; may be null.
    const void* attributes = nullptr;
    std::size_t attribute_stride = 0;
};

/// A tile's depth and owner buffers, `samples` entries a pixel (in pattern order), rows
/// tile_size pixels apart; each holds coverage_padding entries past its end (whole
/// vectors are loaded).
struct DepthTile {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  ///< inclusive pixel bounds
    double* depth = nullptr;
    std::int32_t* owner = nullptr;
    int samples = 1;                        ///< per pixel; 1: the pixel centre
    const glm::i64vec2* offsets = nullptr;  ///< the samples' positions in the pixel, in subpixels (samples > 1)
};

inline constexpr std::size_t coverage_padding = 16;

/// The depth test and write at every sample for every triangle of the run, in order
/// (strict less: the first triangle at a depth keeps the sample). Returns the samples
/// covered before the depth test. Several samples a pixel share a vector (a lane a
/// sample, pixels side by side): when cover_opaque_simd_takes(samples).
std::uint64_t cover_opaque_simd(const OpaqueRun& run, const DepthTile& tile);

/// Whether cover_opaque_simd takes `samples` a pixel on this CPU's target: 1, or a
/// number that divides its vector of doubles (4 on AVX2 and AVX-512).
bool cover_opaque_simd_takes(int samples);

}  // namespace shade
