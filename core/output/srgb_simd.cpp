// Compiled once per SIMD target by Highway's foreach_target.h (as core/render/shading_simd.cpp).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "core/output/srgb_simd.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/contrib/math/math-inl.h>
#include <hwy/highway.h>

#include "core/output/colour.h"
#include "core/output/srgb_simd.h"

#include <algorithm>

// Once, not per target: foreach_target.h includes this file again for each.
#ifndef SHADE_SRGB_SIMD_SHARED
#define SHADE_SRGB_SIMD_SHARED
namespace shade {
namespace {
thread_local std::size_t fallbacks = 0;

float scalar_encode(float v) { return float(srgb_encode(double(std::clamp(v, 0.0f, 1.0f)))); }
}  // namespace
}  // namespace shade
#endif

HWY_BEFORE_NAMESPACE();
namespace shade {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void EncodeInPlace(float* values, std::size_t count) {
    const hn::ScalableTag<double> dd;
    const hn::Rebind<float, decltype(dd)> df;
    const std::size_t lanes = hn::Lanes(dd);
    const auto zero = hn::Zero(dd), one = hn::Set(dd, 1.0), threshold = hn::Set(dd, 0.0031308);
    const auto slope = hn::Set(dd, 12.92), scale = hn::Set(dd, 1.055), offset = hn::Set(dd, 0.055);
    const auto exponent = hn::Set(dd, 1.0 / 2.4), tiny = hn::Set(dd, 1e-300);
    // y's bounds, relative: y ≥ 0 (and ≥ 0.04 on the power's branch, whose error is ≤ 4e-15).
    const auto below = hn::Set(dd, 1.0 - 0x1p-40), above = hn::Set(dd, 1.0 + 0x1p-40);
    alignas(64) float input[16], unsure_lanes[16];
    std::size_t left = 0, i = 0;
    for (; i + lanes <= count; i += lanes) {
        const auto v = hn::LoadU(df, values + i);
        auto x = hn::PromoteTo(dd, v);
        // std::clamp's comparisons exactly: −0 stays −0, NaN stays NaN (and goes scalar).
        x = hn::IfThenElse(hn::Lt(x, zero), zero, x);
        x = hn::IfThenElse(hn::Lt(one, x), one, x);
        const auto linear = hn::Le(x, threshold);
        const auto power = hn::Exp(dd, hn::Mul(hn::Log(dd, hn::Max(x, tiny)), exponent));
        const auto curve = hn::Sub(hn::Mul(scale, power), offset);
        // The linear branch is the scalar's own double (one product); the curve's is bounded.
        const auto low = hn::DemoteTo(df, hn::IfThenElse(linear, hn::Mul(slope, x), hn::Mul(curve, below)));
        const auto high = hn::DemoteTo(df, hn::IfThenElse(linear, hn::Mul(slope, x), hn::Mul(curve, above)));
        // ±0 gives itself (12.92·±0), kept from the input: a compiler may fold the clamp's
        // select into a max, which makes −0 +0.
        hn::StoreU(hn::IfThenElse(hn::Eq(v, hn::Zero(df)), v, low), df, values + i);
        const auto unsure = hn::Or(hn::Ne(low, high), hn::Ne(v, v));  // v is NaN exactly where x is
        if (hn::AllFalse(df, unsure)) continue;
        hn::Store(v, df, input);
        hn::Store(hn::IfThenElseZero(unsure, hn::Set(df, 1.0f)), df, unsure_lanes);
        for (std::size_t l = 0; l < lanes; ++l) {
            if (unsure_lanes[l] == 0.0f) continue;
            values[i + l] = scalar_encode(input[l]);
            ++left;
        }
    }
    fallbacks = left;
    for (; i < count; ++i) values[i] = scalar_encode(values[i]);  // the tail, short of a vector
}

}  // namespace HWY_NAMESPACE
}  // namespace shade
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace shade {

HWY_EXPORT(EncodeInPlace);

void srgb_encode_in_place(float* values, std::size_t count) { HWY_DYNAMIC_DISPATCH(EncodeInPlace)(values, count); }

std::size_t srgb_encode_fallbacks() { return fallbacks; }

}  // namespace shade
#endif  // HWY_ONCE
