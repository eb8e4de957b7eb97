// Display transforms: linear scene light to display code values.
#pragma once

#include <cmath>
#include <string>

namespace shade {

/// IEC 61966-2-1 sRGB transfer functions (the piecewise curve, not a 2.2 power).
template <typename T>
T srgb_encode(T linear) {
    return linear <= T(0.0031308) ? T(12.92) * linear
                                  : T(1.055) * std::pow(linear, T(1.0 / 2.4)) - T(0.055);
}
template <typename T>
T srgb_decode(T encoded) {
    return encoded <= T(0.04045) ? encoded / T(12.92)
                                 : std::pow((encoded + T(0.055)) / T(1.055), T(2.4));
}

enum class TransformKind { none, srgb, gamma };

/// A display transform as named on the command line or in `output.transform`:
/// `none` (clamp), `srgb`, or `gamma:G` (pure power 1/G).
struct DisplayTransform {
    TransformKind kind = TransformKind::srgb;
    float gamma = 2.2f;

    /// Parses the name; returns false (and leaves *this alone) when it is not one.
    bool parse(const std::string& text);
    std::string name() const;

    /// Linear value (any range) to a display value in [0, 1].
    float apply(float linear) const;
};

}  // namespace shade
