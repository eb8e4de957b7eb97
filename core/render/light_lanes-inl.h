// The lights and the viewer at each lane's point, shared by the lighting models of
// core/render/shading_simd.cpp (the lecture's equation and glTF's BRDF): x^e, a spot's
// cone, a light's direction and attenuation, the view vector, and the material fields.
// Included once per SIMD target after foreach_target.h, as lanes-inl.h.
#if defined(SHADE_RENDER_LIGHT_LANES_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SHADE_RENDER_LIGHT_LANES_INL_H_
#undef SHADE_RENDER_LIGHT_LANES_INL_H_
#else
#define SHADE_RENDER_LIGHT_LANES_INL_H_
#endif

#include <algorithm>
#include <cstddef>
#include <vector>

#include <hwy/contrib/math/math-inl.h>
#include <hwy/highway.h>

#include "core/lighting/shading.h"
#include "core/render/lanes-inl.h"
#include "core/render/shading_simd.h"

HWY_BEFORE_NAMESPACE();
namespace shade {
namespace HWY_NAMESPACE {

/// x^e for x in [0, 1] with 0^0 = 1, as specular_power: exp(e·ln x) where x > 0.
HWY_INLINE V power(D d, V x, V e) {
    const auto positive = hn::Gt(x, hn::Zero(d));
    const V safe = hn::IfThenElse(positive, x, hn::Set(d, 1.0f));
    const V p = hn::IfThenElseZero(positive, hn::Exp(d, hn::Mul(e, hn::Log(d, safe))));
    return hn::IfThenElse(hn::Eq(e, hn::Zero(d)), hn::Set(d, 1.0f), p);
}

/// spot_factor of core/lighting/shading.h: GL's exponent inside the cut-off, or glTF's smooth cone.
HWY_INLINE V spot_factor(D d, const SimdLight& light, const Vec3V& l) {
    const Vec3V axis{hn::Set(d, light.spot_direction.x), hn::Set(d, light.spot_direction.y),
                     hn::Set(d, light.spot_direction.z)};
    const V c = hn::Neg(dot(l, axis));
    if (light.spot_shape == SpotShape::gl_exponent) {
        const auto inside = hn::Ge(c, hn::Set(d, light.cos_cutoff));
        if (light.spot_exponent == 0.0f) return hn::IfThenElseZero(inside, hn::Set(d, 1.0f));
        if (hn::AllFalse(d, inside)) return hn::Zero(d);
        return hn::IfThenElseZero(inside, power(d, hn::Max(c, hn::Zero(d)), hn::Set(d, light.spot_exponent)));
    }
    const float scale = 1.0f / std::max(1e-3f, light.cos_inner - light.cos_outer);
    const V t = hn::Min(hn::Max(hn::Mul(hn::Sub(c, hn::Set(d, light.cos_outer)), hn::Set(d, scale)), hn::Zero(d)),
                        hn::Set(d, 1.0f));
    return hn::Mul(t, t);
}

/// The direction to a light and its atten · spot, as add_light of core/lighting/shading.h.
HWY_INLINE void light_at(D d, const SimdLight& light, const Vec3V& p, const Vec3V& n, Vec3V& l, V& scale) {
    l = Vec3V{hn::Set(d, light.to_light.x), hn::Set(d, light.to_light.y), hn::Set(d, light.to_light.z)};
    scale = hn::Set(d, 1.0f);
    if (light.type != LightType::directional) {
        const Vec3V to_light{hn::Sub(hn::Set(d, light.position.x), p.x), hn::Sub(hn::Set(d, light.position.y), p.y),
                             hn::Sub(hn::Set(d, light.position.z), p.z)};
        V dist;
        l = normalize_or(d, to_light, n, &dist);  // a light at the point lights it head-on
        // The distance floored at 1e-6, as attenuation() in core/lighting/shading.h.
        const V df = hn::Max(dist, hn::Set(d, float(min_light_distance)));
        if (light.falloff == Falloff::polynomial) {
            const V denominator = hn::MulAdd(hn::MulAdd(hn::Set(d, light.quadratic), df, hn::Set(d, light.linear)), df,
                                             hn::Set(d, light.constant));
            scale = hn::Div(hn::Set(d, 1.0f), denominator);
        } else {
            V window = hn::Set(d, 1.0f);
            if (light.range > 0.0f) {
                const V r = hn::Div(dist, hn::Set(d, light.range));
                const V r2 = hn::Mul(r, r);
                const V w = hn::Min(hn::Max(hn::NegMulAdd(r2, r2, hn::Set(d, 1.0f)), hn::Zero(d)), hn::Set(d, 1.0f));
                window = hn::Mul(w, w);
            }
            scale = hn::Div(window, hn::Mul(df, df));
        }
        if (light.type == LightType::spot && light.has_cone) scale = hn::Mul(scale, spot_factor(d, light, l));
    }
}

/// The infinite viewer's direction in every lane.
HWY_INLINE Vec3V view_direction(D d, const SimdLighting& lighting) {
    return {hn::Set(d, lighting.view_direction.x), hn::Set(d, lighting.view_direction.y),
            hn::Set(d, lighting.view_direction.z)};
}

/// The unit vector from each point toward the eye, `fallback` where a point is at the eye.
HWY_INLINE Vec3V toward_eye(D d, const SimdLighting& lighting, const Vec3V& p, const Vec3V& fallback) {
    const Vec3V to_eye{hn::Sub(hn::Set(d, lighting.eye.x), p.x), hn::Sub(hn::Set(d, lighting.eye.y), p.y),
                       hn::Sub(hn::Set(d, lighting.eye.z), p.z)};
    return normalize_or(d, to_eye, fallback);
}

/// A reader of the lanes' material fields: one material (a tile of one draw, the common
/// case) is broadcast, not gathered, as gathers are most of a lane shader's cost; a
/// material per point (SimdMaterials::per_point) is loaded from the lanes' own rows i….
HWY_INLINE auto material_fields(D d, const SimdMaterials& materials, VI index, std::size_t i) {
    const bool one_material = materials.size() == 1 && !materials.per_point, per_point = materials.per_point;
    return [d, one_material, per_point, index, i](const std::vector<float>& field) {
        if (per_point) return hn::LoadU(d, field.data() + i);
        return one_material ? hn::Set(d, field[0]) : hn::GatherIndex(d, field.data(), index);
    };
}

}  // namespace HWY_NAMESPACE
}  // namespace shade
HWY_AFTER_NAMESPACE();

#endif  // SHADE_RENDER_LIGHT_LANES_INL_H_
