// The last guard before an image leaves the renderer: a value that is not finite
// (an intensity of 1e30 times a diffuse of 1e10 overflows float) is replaced by a
// stated value and counted, so it is reported, never written silently.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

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

inline NonFiniteCount replace_non_finite(float* values, std::size_t count) {
    NonFiniteCount n;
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

}  // namespace shade
