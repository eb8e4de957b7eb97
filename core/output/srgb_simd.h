// The sRGB encoding of a display image's values in SIMD lanes, giving exactly the floats
// of the scalar float(srgb_encode(double(clamp(v, 0, 1)))): pow(x, 1/2.4) in double as
// exp(ln x / 2.4) (Highway's Log, 4 ulp, and Exp, 1 ulp: within 4e-15 of the scalar's
// double, 1.055·p − 0.055 ≥ 0.04: 1e-13 relative), and a lane keeps it only when
// y·(1 ± 2⁻⁴⁰) (9e-13) round to the same float, so the scalar's double, inside that
// interval, rounds to it too (on the linear branch the two compute the same double);
// the other lanes (a few values in 10^5, and NaN) are computed by the scalar formula.
#pragma once

#include <cstddef>

namespace shade {

/// values[i] = float(srgb_encode(double(std::clamp(values[i], 0.0f, 1.0f)))) for i < count.
void srgb_encode_in_place(float* values, std::size_t count);

/// How many values the last srgb_encode_in_place on this thread left to the scalar
/// formula (tests).
std::size_t srgb_encode_fallbacks();

}  // namespace shade
