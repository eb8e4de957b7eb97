// The last guard before an image leaves the renderer: a value that is not finite
// (an intensity of 1e30 times a diffuse of 1e10 overflows float) is replaced by a
// stated value and counted, so it is reported, never written silently.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "core/output/image.h"

namespace shade {

struct NonFiniteCount {
    std::uint64_t nan = 0, inf = 0;
    std::uint64_t total() const { return nan + inf; }
    NonFiniteCount& operator+=(const NonFiniteCount& o) {
        nan += o.nan;
        inf += o.inf;
        return *this;
    }
};

/// The values NaN and ±Inf become: 0, and ±the largest float (a half EXR then clamps
/// that to ±65504 as it does any value beyond its range).
inline constexpr float nan_replacement = 0.0f;
inline constexpr float inf_replacement = std::numeric_limits<float>::max();

/// Whether any of the values is Inf or NaN: the first pass, which only looks, in SIMD
/// lanes (core/render/shading_simd.cpp): values are almost always all finite, and then nothing
/// more is done.
bool any_non_finite(const float* values, std::size_t count);

inline NonFiniteCount replace_non_finite(float* values, std::size_t count) {
    NonFiniteCount n;
    if (!any_non_finite(values, count)) return n;
    for (std::size_t i = 0; i < count; ++i) {
        float& v = values[i];
        if (std::isfinite(v)) continue;
        if (std::isnan(v)) {
            v = nan_replacement;
            ++n.nan;
        } else {
            v = std::copysign(inf_replacement, v);
            ++n.inf;
        }
    }
    return n;
}

/// The same over the rectangle [x0, x1] × [y0, y1] of an image's pixels (a tile, while
/// it is still in cache) and of an optional per-pixel float plane of the same size.
inline NonFiniteCount replace_non_finite(Image& image, int x0, int y0, int x1, int y1, float* plane = nullptr) {
    NonFiniteCount n;
    const std::size_t row = std::size_t(x1 - x0 + 1);
    for (int y = y0; y <= y1; ++y) {
        n += replace_non_finite(&image.at(x0, y).x, row * 4);
        if (plane) n += replace_non_finite(plane + std::size_t(y) * std::size_t(image.width) + std::size_t(x0), row);
    }
    return n;
}

}  // namespace shade
