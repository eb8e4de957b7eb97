// Compiled once per SIMD target (see core/render/shading_simd.cpp) and without fused
// multiply-adds (core/CMakeLists.txt): each lane computes what the scalar code does.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "core/render/vertex_simd.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/highway.h>

#include "core/render/vertex_simd.h"

#include <algorithm>
#include <cmath>

#ifndef SHADE_RENDER_VERTEX_SIMD_SCALAR_  // once, not per target
#define SHADE_RENDER_VERTEX_SIMD_SCALAR_
namespace shade {
namespace {

/// One vertex as the vertex stage computes it: glm's products (column by column, the
/// pairs summed first), the outcode, and the projection where it is inside.
inline void project_one(const ProjectionInputs& in, std::size_t i, ScreenVertex* screen, std::uint8_t* codes) {
    const glm::vec3 world(in.world_from_object * glm::vec4(in.positions[i], 1.0f));
    const glm::dvec4 clip = in.clip_from_world * glm::dvec4(glm::dvec3(world), 1.0);
    codes[i] = outcode(clip, in.planes);
    if (codes[i] == 0) project_vertex(clip, in.width, in.height, screen[i]);
}

}  // namespace
}  // namespace shade
#endif

HWY_BEFORE_NAMESPACE();
namespace shade {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void ProjectVertices(const ProjectionInputs& in, std::size_t begin, std::size_t end, ScreenVertex* screen,
                     std::uint8_t* codes) {
    const hn::ScalableTag<double> dd;
    const hn::Rebind<float, decltype(dd)> df;
    const hn::RebindToSigned<decltype(dd)> di;
    using VD = hn::Vec<decltype(dd)>;
    using VF = hn::Vec<decltype(df)>;
    const std::size_t lanes = hn::Lanes(dd);
    std::size_t i = begin;
    if (in.planes.standard) {
        const glm::mat4& m = in.world_from_object;
        const glm::dmat4& c = in.clip_from_world;
        const VD guard_x = hn::Set(dd, in.planes.guard_x), guard_y = hn::Set(dd, in.planes.guard_y);
        const VD zero = hn::Zero(dd), half = hn::Set(dd, 0.5), one = hn::Set(dd, 1.0);
        const VD width = hn::Set(dd, double(in.width)), height = hn::Set(dd, double(in.height));
        const VD lo = hn::Set(dd, -max_pixel_coordinate), hi = hn::Set(dd, max_pixel_coordinate);
        const VD subpixels = hn::Set(dd, double(subpixel_one)), infinity = hn::Set(dd, HUGE_VAL);
        alignas(64) float px[hn::MaxLanes(df)], py[hn::MaxLanes(df)], pz[hn::MaxLanes(df)];
        alignas(64) double fx[hn::MaxLanes(dd)], fy[hn::MaxLanes(dd)], fz[hn::MaxLanes(dd)], inv[hn::MaxLanes(dd)];
        alignas(64) std::int64_t sx[hn::MaxLanes(di)], sy[hn::MaxLanes(di)], code[hn::MaxLanes(di)];
        for (; i + lanes <= end; i += lanes) {
            for (std::size_t l = 0; l < lanes; ++l) {
                const glm::vec3& p = in.positions[i + l];
                px[l] = p.x, py[l] = p.y, pz[l] = p.z;
            }
            const VF x = hn::Load(df, px), y = hn::Load(df, py), z = hn::Load(df, pz);
            // glm's mat4 · vec4: (m0·x + m1·y) + (m2·z + m3·1), per row.
            const auto world_row = [&](int r) {
                const VF xy = hn::Add(hn::Mul(hn::Set(df, m[0][r]), x), hn::Mul(hn::Set(df, m[1][r]), y));
                return hn::PromoteTo(dd, hn::Add(xy, hn::Add(hn::Mul(hn::Set(df, m[2][r]), z), hn::Set(df, m[3][r]))));
            };
            const VD wx = world_row(0), wy = world_row(1), wz = world_row(2);
            const auto clip_row = [&](int r) {
                const VD xy = hn::Add(hn::Mul(hn::Set(dd, c[0][r]), wx), hn::Mul(hn::Set(dd, c[1][r]), wy));
                return hn::Add(xy, hn::Add(hn::Mul(hn::Set(dd, c[2][r]), wz), hn::Set(dd, c[3][r])));
            };
            const VD cx = clip_row(0), cy = clip_row(1), cz = clip_row(2), cw = clip_row(3);
            const VD sum = hn::Add(hn::Add(hn::Add(cx, cy), cz), cw);
            if (!hn::AllTrue(dd, hn::Lt(hn::Abs(sum), infinity))) {  // a NaN or infinity: the scalar checks
                for (std::size_t l = 0; l < lanes; ++l) project_one(in, i + l, screen, codes);
                continue;
            }
            // outcode's standard planes, a bit each where the distance is < 0.
            const VD gw_x = hn::Mul(guard_x, cw), gw_y = hn::Mul(guard_y, cw);
            const auto bit = [&](VD distance, int b) {
                return hn::IfThenElseZero(hn::RebindMask(di, hn::Lt(distance, zero)),
                                          hn::Set(di, std::int64_t(1) << b));
            };
            auto bits = hn::Or(hn::Or(bit(hn::Add(cz, cw), 0), bit(hn::Sub(cw, cz), 1)),
                               hn::Or(bit(hn::Sub(gw_x, cx), 2), bit(hn::Add(gw_x, cx), 3)));
            bits = hn::Or(bits, hn::Or(bit(hn::Sub(gw_y, cy), 4), bit(hn::Add(gw_y, cy), 5)));
            bits = hn::Or(bits, hn::IfThenElseZero(hn::RebindMask(di, hn::Not(hn::Gt(cw, zero))),
                                                   hn::Set(di, std::int64_t(outcode_unprojectable))));
            // project_vertex: computed in every lane, kept where the code is 0.
            const VD inv_w = hn::Div(one, cw);
            const VD x_pixels = hn::Mul(hn::Add(hn::Mul(hn::Mul(cx, inv_w), half), half), width);
            const VD y_pixels = hn::Mul(hn::Sub(half, hn::Mul(hn::Mul(cy, inv_w), half)), height);
            // std::clamp(v, lo, hi): v < lo ? lo : hi < v ? hi : v.
            const auto clamp = [&](VD v, VD low, VD high) {
                return hn::IfThenElse(hn::Lt(v, low), low, hn::IfThenElse(hn::Lt(high, v), high, v));
            };
            const auto snap = [&](VD v) {  // round_to_int: truncation of v ± 0.5
                const VD s = hn::Mul(clamp(v, lo, hi), subpixels);
                return hn::ConvertTo(di, hn::Add(s, hn::CopySign(half, s)));
            };
            const VD depth = clamp(hn::Add(hn::Mul(hn::Mul(cz, inv_w), half), half), zero, one);
            hn::Store(x_pixels, dd, fx), hn::Store(y_pixels, dd, fy), hn::Store(depth, dd, fz);
            hn::Store(inv_w, dd, inv);
            hn::Store(snap(x_pixels), di, sx), hn::Store(snap(y_pixels), di, sy), hn::Store(bits, di, code);
            for (std::size_t l = 0; l < lanes; ++l) {
                codes[i + l] = std::uint8_t(code[l]);
                if (code[l] != 0) continue;
                ScreenVertex& s = screen[i + l];
                s.fx = fx[l], s.fy = fy[l], s.z = fz[l], s.inv_w = inv[l];
                s.x = std::int32_t(sx[l]), s.y = std::int32_t(sy[l]);
            }
        }
    }
    for (; i < end; ++i) project_one(in, i, screen, codes);
}

}  // namespace HWY_NAMESPACE
}  // namespace shade
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace shade {

HWY_EXPORT(ProjectVertices);

void project_vertices(const ProjectionInputs& in, std::size_t begin, std::size_t end, ScreenVertex* screen,
                      std::uint8_t* codes) {
    HWY_DYNAMIC_DISPATCH(ProjectVertices)(in, begin, end, screen, codes);
}

void project_vertices_scalar(const ProjectionInputs& in, std::size_t begin, std::size_t end, ScreenVertex* screen,
                             std::uint8_t* codes) {
    for (std::size_t i = begin; i < end; ++i) project_one(in, i, screen, codes);
}

}  // namespace shade
#endif  // HWY_ONCE
