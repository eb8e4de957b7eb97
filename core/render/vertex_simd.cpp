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

inline void world_normal_of_one(const SurfaceInputs& in, std::uint32_t i, glm::vec3& world, glm::vec3& normal) {
    world = glm::vec3(in.world_from_object * glm::vec4(in.positions[i], 1.0f));
    normal = safe_normalize(in.normal_matrix * in.normals[i]);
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

void WorldNormals(const SurfaceInputs& in, const std::uint32_t* indices, std::size_t count, glm::vec3* world,
                  glm::vec3* normal) {
    const hn::ScalableTag<float> df;
    using VF = hn::Vec<decltype(df)>;
    const std::size_t lanes = hn::Lanes(df);
    const glm::mat4& m = in.world_from_object;
    const glm::mat3& nm = in.normal_matrix;
    const VF zero = hn::Zero(df), infinity = hn::Set(df, HUGE_VALF);
    alignas(64) float p[3][hn::MaxLanes(df)], n[3][hn::MaxLanes(df)], w[3][hn::MaxLanes(df)], o[3][hn::MaxLanes(df)];
    std::size_t k = 0;
    for (; k + lanes <= count; k += lanes) {
        for (std::size_t l = 0; l < lanes; ++l) {
            const glm::vec3 &position = in.positions[indices[k + l]], &direction = in.normals[indices[k + l]];
            for (int a = 0; a < 3; ++a) p[a][l] = position[a], n[a][l] = direction[a];
        }
        const VF x = hn::Load(df, p[0]), y = hn::Load(df, p[1]), z = hn::Load(df, p[2]);
        const VF nx = hn::Load(df, n[0]), ny = hn::Load(df, n[1]), nz = hn::Load(df, n[2]);
        VF t[3];
        for (int r = 0; r < 3; ++r) {
            // glm's mat4 · vec4, (m0·x + m1·y) + (m2·z + m3·1), and mat3 · vec3, (m0·x + m1·y) + m2·z.
            const VF xy = hn::Add(hn::Mul(hn::Set(df, m[0][r]), x), hn::Mul(hn::Set(df, m[1][r]), y));
            hn::Store(hn::Add(xy, hn::Add(hn::Mul(hn::Set(df, m[2][r]), z), hn::Set(df, m[3][r]))), df, w[r]);
            t[r] = hn::Add(hn::Add(hn::Mul(hn::Set(df, nm[0][r]), nx), hn::Mul(hn::Set(df, nm[1][r]), ny)),
                           hn::Mul(hn::Set(df, nm[2][r]), nz));
        }
        // safe_normalize: v / |v| where |v| = sqrt((x² + y²) + z²) is > 0 and finite, else 0.
        const VF length = hn::Sqrt(hn::Add(hn::Add(hn::Mul(t[0], t[0]), hn::Mul(t[1], t[1])), hn::Mul(t[2], t[2])));
        const auto usable = hn::And(hn::Gt(length, zero), hn::Lt(length, infinity));
        const VF divisor = hn::IfThenElse(usable, length, hn::Set(df, 1.0f));
        for (int r = 0; r < 3; ++r) hn::Store(hn::IfThenElseZero(usable, hn::Div(t[r], divisor)), df, o[r]);
        for (std::size_t l = 0; l < lanes; ++l) {
            world[k + l] = glm::vec3(w[0][l], w[1][l], w[2][l]);
            normal[k + l] = glm::vec3(o[0][l], o[1][l], o[2][l]);
        }
    }
    for (; k < count; ++k) world_normal_of_one(in, indices[k], world[k], normal[k]);
}

}  // namespace HWY_NAMESPACE
}  // namespace shade
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace shade {

HWY_EXPORT(ProjectVertices);
HWY_EXPORT(WorldNormals);

void world_normals(const SurfaceInputs& in, const std::uint32_t* indices, std::size_t count, glm::vec3* world,
                   glm::vec3* normal) {
    HWY_DYNAMIC_DISPATCH(WorldNormals)(in, indices, count, world, normal);
}

void world_normals_scalar(const SurfaceInputs& in, const std::uint32_t* indices, std::size_t count, glm::vec3* world,
                          glm::vec3* normal) {
    for (std::size_t k = 0; k < count; ++k) world_normal_of_one(in, indices[k], world[k], normal[k]);
}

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
