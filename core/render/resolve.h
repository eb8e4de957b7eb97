// The last stage of the per-pixel path (coverage → visibility → shade → resolve):
// a tile's shaded samples into its pixels, in linear light. Every pixel of the tile
// is written: its colour, or the background where no surface is seen. Used by the
// SIMD kernel; the scalar kernels of core/render/kernels.cpp blend and resolve per
// pixel as they shade, and stay the reference.
#pragma once

#include <cstddef>
#include <cstdint>

#include <glm/glm.hpp>

#include "core/output/image.h"

namespace shade {

/// The pixels [x0, x1] × [y0, y1] a tile resolves into.
struct TileBounds {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

/// One sample per pixel: `owner` has a row of tile_size entries per pixel row
/// (≥ 0: seen), and r, g, b one colour per seen sample in row order.
/// In SIMD lanes (pixels copied, so the same as resolve_one_sample_scalar's).
void resolve_one_sample(const std::int32_t* owner, const float* r, const float* g, const float* b,
                        const TileBounds& tile, const glm::vec4& background, Image& image);
/// The scalar reference of resolve_one_sample.
void resolve_one_sample_scalar(const std::int32_t* owner, const float* r, const float* g, const float* b,
                               const TileBounds& tile, const glm::vec4& background, Image& image);

/// Several samples per pixel: sample k's colour (r, g, b)[k] belongs to tile pixel
/// pixel_of[k] (y·tile_size + x), the samples in pixel order. A pixel is the mean of its samples, the background
/// standing in for those not covered (its alpha too: the covered share plus the
/// background's alpha times the rest).
void resolve_samples(const std::int32_t* pixel_of, const float* r, const float* g, const float* b, std::size_t count,
                     int samples, const TileBounds& tile, const glm::vec4& background, Image& image);
/// The scalar reference of resolve_samples (at 4 samples a pixel the lanes take whole pixels).
void resolve_samples_scalar(const std::int32_t* pixel_of, const float* r, const float* g, const float* b,
                            std::size_t count, int samples, const TileBounds& tile, const glm::vec4& background,
                            Image& image);

}  // namespace shade
