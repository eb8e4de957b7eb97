// Compiled once per SIMD target (see core/render/shading_simd.cpp) and without fused
// multiply-adds (core/CMakeLists.txt): each lane computes what the scalar code does.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "core/render/planes_simd.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/highway.h>

#include "core/render/planes_simd.h"

#include <algorithm>
#include <cmath>

#ifndef SHADE_RENDER_PLANES_SIMD_SCALAR_  // once, not per target
#define SHADE_RENDER_PLANES_SIMD_SCALAR_
namespace shade {
namespace {

/// One triangle's planes: edge i (opposite corner i) from corner i+1 to i+2, times 1/w_i;
/// then all nine scaled by the largest magnitude (q's common factor cancels in the
/// weights, and float keeps its range whatever 1/w was).
inline void planes_of_one(const PlaneCorners& in, std::size_t t, int x0, int y0, float* const (&a)[3],
                          float* const (&b)[3], float* const (&c)[3]) {
    double pa[3], pb[3], pc[3];
    for (int i = 0; i < 3; ++i) {
        const int from = (i + 1) % 3, to = (i + 2) % 3;
        const double dx = in.fx[to][t] - in.fx[from][t], dy = in.fy[to][t] - in.fy[from][t];
        pa[i] = -dy * in.inv_w[i][t];
        pb[i] = dx * in.inv_w[i][t];
        pc[i] = (dy * (in.fx[from][t] - x0) - dx * (in.fy[from][t] - y0)) * in.inv_w[i][t];
    }
    double scale = 0.0;
    for (int k = 0; k < 3; ++k) scale = std::max({scale, std::abs(pa[k]), std::abs(pb[k]), std::abs(pc[k])});
    const double inv = scale > 0.0 ? 1.0 / scale : 1.0;
    for (int k = 0; k < 3; ++k)
        a[k][t] = float(pa[k] * inv), b[k][t] = float(pb[k] * inv), c[k][t] = float(pc[k] * inv);
}

}  // namespace
}  // namespace shade
#endif

HWY_BEFORE_NAMESPACE();
namespace shade {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void TrianglePlanes(const PlaneCorners& in, std::size_t count, int x0, int y0, float* const (&a)[3],
                    float* const (&b)[3], float* const (&c)[3]) {
    const hn::ScalableTag<double> dd;
    const hn::Rebind<float, decltype(dd)> df;
    using VD = hn::Vec<decltype(dd)>;
    const std::size_t lanes = hn::Lanes(dd);
    const VD tile_x = hn::Set(dd, double(x0)), tile_y = hn::Set(dd, double(y0));
    for (std::size_t t = 0; t < count; t += lanes) {
        VD fx[3], fy[3], inv_w[3];
        for (int k = 0; k < 3; ++k) {
            fx[k] = hn::LoadU(dd, in.fx[k] + t), fy[k] = hn::LoadU(dd, in.fy[k] + t);
            inv_w[k] = hn::LoadU(dd, in.inv_w[k] + t);
        }
        VD pa[3], pb[3], pc[3];
        VD scale = hn::Zero(dd);
        for (int i = 0; i < 3; ++i) {
            const int from = (i + 1) % 3, to = (i + 2) % 3;
            const VD dx = hn::Sub(fx[to], fx[from]), dy = hn::Sub(fy[to], fy[from]);
            pa[i] = hn::Mul(hn::Neg(dy), inv_w[i]);
            pb[i] = hn::Mul(dx, inv_w[i]);
            pc[i] = hn::Mul(hn::Sub(hn::Mul(dy, hn::Sub(fx[from], tile_x)), hn::Mul(dx, hn::Sub(fy[from], tile_y))),
                            inv_w[i]);
        }
        // The largest magnitude (the maximum of exact values: the order is free).
        for (int k = 0; k < 3; ++k)
            scale = hn::Max(scale, hn::Max(hn::Abs(pa[k]), hn::Max(hn::Abs(pb[k]), hn::Abs(pc[k]))));
        const auto positive = hn::Gt(scale, hn::Zero(dd));
        const VD inv = hn::IfThenElse(
            positive, hn::Div(hn::Set(dd, 1.0), hn::IfThenElse(positive, scale, hn::Set(dd, 1.0))), hn::Set(dd, 1.0));
        for (int k = 0; k < 3; ++k) {
            hn::StoreU(hn::DemoteTo(df, hn::Mul(pa[k], inv)), df, a[k] + t);
            hn::StoreU(hn::DemoteTo(df, hn::Mul(pb[k], inv)), df, b[k] + t);
            hn::StoreU(hn::DemoteTo(df, hn::Mul(pc[k], inv)), df, c[k] + t);
        }
    }
}

}  // namespace HWY_NAMESPACE
}  // namespace shade
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace shade {

HWY_EXPORT(TrianglePlanes);

void triangle_planes(const PlaneCorners& corners, std::size_t count, int x0, int y0, float* const (&a)[3],
                     float* const (&b)[3], float* const (&c)[3]) {
    HWY_DYNAMIC_DISPATCH(TrianglePlanes)(corners, count, x0, y0, a, b, c);
}

void triangle_planes_scalar(const PlaneCorners& corners, std::size_t count, int x0, int y0, float* const (&a)[3],
                            float* const (&b)[3], float* const (&c)[3]) {
    for (std::size_t t = 0; t < count; ++t) planes_of_one(corners, t, x0, y0, a, b, c);
}

}  // namespace shade
#endif  // HWY_ONCE
