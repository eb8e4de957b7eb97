// The environment's light at each lane (core/lighting/environment.h in lanes): the
// irradiance from its spherical harmonics, the prefiltered radiance and the split sum's
// table, looked up by gathers. Included once per SIMD target after foreach_target.h, as
// lanes-inl.h.
#if defined(SHADE_RENDER_ENVIRONMENT_LANES_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SHADE_RENDER_ENVIRONMENT_LANES_INL_H_
#undef SHADE_RENDER_ENVIRONMENT_LANES_INL_H_
#else
#define SHADE_RENDER_ENVIRONMENT_LANES_INL_H_
#endif

#include <algorithm>
#include <cstddef>

#include <hwy/contrib/math/math-inl.h>
#include <hwy/highway.h>

#include "core/lighting/environment.h"
#include "core/render/lanes-inl.h"
#include "core/render/shading_simd.h"

HWY_BEFORE_NAMESPACE();
namespace shade {
namespace HWY_NAMESPACE {

constexpr float simd_pi = 3.14159265358979323846f;

/// atan2(y, x) from Highway's Atan (contrib/math has no atan2): the quadrant restored.
HWY_INLINE V atan2(D d, V y, V x) {
    const auto x_zero = hn::Eq(x, hn::Zero(d));
    const V a = hn::Atan(d, hn::Div(y, hn::IfThenElse(x_zero, hn::Set(d, 1.0f), x)));
    const auto up = hn::Ge(y, hn::Zero(d));
    const V turned = hn::IfThenElse(up, hn::Add(a, hn::Set(d, simd_pi)), hn::Sub(a, hn::Set(d, simd_pi)));
    const V half = hn::IfThenElse(up, hn::Set(d, 0.5f * simd_pi), hn::Set(d, -0.5f * simd_pi));
    return hn::IfThenElse(x_zero, half, hn::IfThenElse(hn::Lt(x, hn::Zero(d)), turned, a));
}

/// A world direction in the environment's frame (Environment::local).
HWY_INLINE Vec3V env_local(D d, const Environment& env, const Vec3V& w) {
    const V cr = hn::Set(d, env.cos_rotation()), sr = hn::Set(d, env.sin_rotation());
    return {hn::MulSub(cr, w.x, hn::Mul(sr, w.z)), w.y, hn::MulAdd(sr, w.x, hn::Mul(cr, w.z))};
}

/// E(n)/π from the convolved SH coefficients (Environment::irradiance_over_pi).
HWY_INLINE void env_irradiance(D d, const Environment& env, const Vec3V& n_world, V e[3]) {
    const Vec3V zero{hn::Zero(d), hn::Zero(d), hn::Zero(d)};
    const Vec3V n = normalize_or(d, env_local(d, env, n_world), zero);
    const float c0 = float(sh_c0), c1 = float(sh_c1), c2 = float(sh_c2), c3 = float(sh_c3), c4 = float(sh_c4);
    const V y[9] = {hn::Set(d, c0),
                    hn::Mul(hn::Set(d, c1), n.y),
                    hn::Mul(hn::Set(d, c1), n.z),
                    hn::Mul(hn::Set(d, c1), n.x),
                    hn::Mul(hn::Set(d, c2), hn::Mul(n.x, n.y)),
                    hn::Mul(hn::Set(d, c2), hn::Mul(n.y, n.z)),
                    hn::Mul(hn::Set(d, c3), hn::MulSub(hn::Set(d, 3.0f), hn::Mul(n.z, n.z), hn::Set(d, 1.0f))),
                    hn::Mul(hn::Set(d, c2), hn::Mul(n.x, n.z)),
                    hn::Mul(hn::Set(d, c4), hn::MulSub(n.x, n.x, hn::Mul(n.y, n.y)))};
    const auto& sh = env.sh();
    for (int c = 0; c < 3; ++c) {
        V sum = hn::Zero(d);
        for (int k = 0; k < 9; ++k) sum = hn::MulAdd(hn::Set(d, sh[std::size_t(k)][c]), y[k], sum);
        // No normal: the average radiance, as the scalar code.
        const auto has_normal = hn::Gt(dot(n, n), hn::Zero(d));
        e[c] = hn::IfThenElse(has_normal, hn::Max(sum, hn::Zero(d)), hn::Set(d, sh[0][c] * c0));
    }
}

/// Where a world direction lands in the environment's images (Environment::uv_of).
HWY_INLINE void env_uv(D d, const Environment& env, const Vec3V& dir, V& u, V& v) {
    const Vec3V l = env_local(d, env, dir);
    const V len = hn::Sqrt(dot(l, l));
    const auto ok = hn::Gt(len, hn::Zero(d));
    const V y = hn::Div(l.y, hn::IfThenElse(ok, len, hn::Set(d, 1.0f)));
    u = hn::MulAdd(atan2(d, l.x, hn::Neg(l.z)), hn::Set(d, 0.5f / simd_pi), hn::Set(d, 0.5f));
    v = hn::Mul(hn::Acos(d, hn::Min(hn::Max(y, hn::Set(d, -1.0f)), hn::Set(d, 1.0f))), hn::Set(d, 1.0f / simd_pi));
    u = hn::IfThenElse(ok, u, hn::Set(d, 0.5f));
    v = hn::IfThenElse(ok, v, hn::Set(d, 0.5f));
}

/// An equirectangular image at (u, v), bilinear, wrapping in u and clamped in v, by
/// gathers (the texels are RGB floats).
HWY_INLINE void env_bilinear(D d, const EquirectImage& image, V u, V v, V out[3]) {
    const DI di;
    const V fx = hn::MulSub(u, hn::Set(d, float(image.width)), hn::Set(d, 0.5f));
    const V fy = hn::MulSub(v, hn::Set(d, float(image.height)), hn::Set(d, 0.5f));
    const V x0f = hn::Floor(fx), y0f = hn::Floor(fy);
    const V tx = hn::Sub(fx, x0f), ty = hn::Sub(fy, y0f);
    // Highway 1.0 compares signed integers with Lt and Gt only.
    const VI w = hn::Set(di, image.width), one = hn::Set(di, 1), w_last = hn::Set(di, image.width - 1);
    VI x0 = hn::ConvertTo(di, x0f);
    x0 = hn::IfThenElse(hn::Lt(x0, hn::Zero(di)), hn::Add(x0, w), x0);
    x0 = hn::IfThenElse(hn::Gt(x0, w_last), hn::Sub(x0, w), x0);
    VI x1 = hn::Add(x0, one);
    x1 = hn::IfThenElse(hn::Gt(x1, w_last), hn::Sub(x1, w), x1);
    const VI top = hn::Set(di, image.height - 1);
    const VI y0i = hn::ConvertTo(di, y0f);
    const VI y0 = hn::Min(hn::Max(y0i, hn::Zero(di)), top), y1 = hn::Min(hn::Max(hn::Add(y0i, one), hn::Zero(di)), top);
    const VI three = hn::Set(di, 3);
    const VI i00 = hn::Mul(hn::Add(hn::Mul(y0, w), x0), three), i01 = hn::Mul(hn::Add(hn::Mul(y0, w), x1), three);
    const VI i10 = hn::Mul(hn::Add(hn::Mul(y1, w), x0), three), i11 = hn::Mul(hn::Add(hn::Mul(y1, w), x1), three);
    const float* base = &image.texels.data()->x;
    for (int c = 0; c < 3; ++c) {
        const float* channel = base + c;
        const V a = hn::GatherIndex(d, channel, i00), b = hn::GatherIndex(d, channel, i01);
        const V e = hn::GatherIndex(d, channel, i10), f = hn::GatherIndex(d, channel, i11);
        const V row0 = hn::MulAdd(tx, hn::Sub(b, a), a), row1 = hn::MulAdd(tx, hn::Sub(f, e), e);
        out[c] = hn::MulAdd(ty, hn::Sub(row1, row0), row0);
    }
}

/// (A, B) of the split sum from the DFG table (Environment::dfg), gathered.
HWY_INLINE void env_dfg(D d, const Environment& env, V n_dot_v, V roughness, V& a, V& b) {
    const DI di;
    constexpr int size = Environment::dfg_size;
    const V x = hn::Min(hn::Max(hn::MulSub(n_dot_v, hn::Set(d, float(size)), hn::Set(d, 0.5f)), hn::Zero(d)),
                        hn::Set(d, float(size - 1)));
    const V y = hn::Mul(hn::Min(hn::Max(roughness, hn::Zero(d)), hn::Set(d, 1.0f)), hn::Set(d, float(size - 1)));
    const V x0f = hn::Floor(x), y0f = hn::Floor(y);
    const V tx = hn::Sub(x, x0f), ty = hn::Sub(y, y0f);
    const VI last = hn::Set(di, size - 1), one = hn::Set(di, 1), n = hn::Set(di, size), two = hn::Set(di, 2);
    const VI x0 = hn::ConvertTo(di, x0f), y0 = hn::ConvertTo(di, y0f);
    const VI x1 = hn::Min(hn::Add(x0, one), last), y1 = hn::Min(hn::Add(y0, one), last);
    const VI i00 = hn::Mul(hn::Add(hn::Mul(y0, n), x0), two), i01 = hn::Mul(hn::Add(hn::Mul(y0, n), x1), two);
    const VI i10 = hn::Mul(hn::Add(hn::Mul(y1, n), x0), two), i11 = hn::Mul(hn::Add(hn::Mul(y1, n), x1), two);
    const float* table = &env.dfg_table().data()->x;
    V out[2];
    for (int c = 0; c < 2; ++c) {
        const V p = hn::GatherIndex(d, table + c, i00), q = hn::GatherIndex(d, table + c, i01);
        const V r = hn::GatherIndex(d, table + c, i10), s = hn::GatherIndex(d, table + c, i11);
        const V row0 = hn::MulAdd(tx, hn::Sub(q, p), p), row1 = hn::MulAdd(tx, hn::Sub(s, r), r);
        out[c] = hn::MulAdd(ty, hn::Sub(row1, row0), row0);
    }
    a = out[0];
    b = out[1];
}

/// The radiance prefiltered about r for each lane's roughness (Environment::prefiltered):
/// gathered from the two levels when the lanes share one roughness (one material), else
/// looked up lane by lane.
HWY_INLINE void env_prefiltered(D d, const Environment& env, const Vec3V& r, V roughness, V out[3]) {
    alignas(64) float lanes_roughness[simd_max_lanes];
    hn::Store(roughness, d, lanes_roughness);
    const float first = lanes_roughness[0];
    if (hn::AllTrue(d, hn::Eq(roughness, hn::Set(d, first)))) {
        const float level = std::clamp(first, 0.0f, 1.0f) * float(Environment::prefiltered_levels - 1);
        const int lo = int(level), hi = std::min(lo + 1, Environment::prefiltered_levels - 1);
        V u, v;
        env_uv(d, env, r, u, v);
        env_bilinear(d, env.level(lo), u, v, out);
        if (hi != lo && level > float(lo)) {
            V upper[3];
            env_bilinear(d, env.level(hi), u, v, upper);
            const V t = hn::Set(d, level - float(lo));
            for (int c = 0; c < 3; ++c) out[c] = hn::MulAdd(t, hn::Sub(upper[c], out[c]), out[c]);
        }
        return;
    }
    alignas(64) float x[simd_max_lanes], y[simd_max_lanes], z[simd_max_lanes], o[3][simd_max_lanes];
    hn::Store(r.x, d, x), hn::Store(r.y, d, y), hn::Store(r.z, d, z);
    for (std::size_t k = 0; k < hn::Lanes(d); ++k) {
        const glm::vec3 c = env.prefiltered(glm::vec3(x[k], y[k], z[k]), lanes_roughness[k]);
        o[0][k] = c.x, o[1][k] = c.y, o[2][k] = c.z;
    }
    for (int c = 0; c < 3; ++c) out[c] = hn::Load(d, o[c]);
}

}  // namespace HWY_NAMESPACE
}  // namespace shade
HWY_AFTER_NAMESPACE();

#endif  // SHADE_RENDER_ENVIRONMENT_LANES_INL_H_
