// The lighting equation, in one place: the classic model of the lecture, as OpenGL
// 2.1 states it (section 2.14.1; docs/lighting.md gives each term and its sources):
//
//   colour = m_emission + a_global ⊗ m_ambient
//          + Σ_k atten_k · spot_k · ( a_k ⊗ m_ambient
//                                   + max(n·l, 0) · d_k ⊗ m_diffuse
//                                   + f_k · spec_k · s_k ⊗ m_specular )
//
// Pure functions, generic over the scalar so a float64 reference exists.
// Every vector is in world space; l points from the surface to the light, v from
// the surface to the eye, n is the unit surface normal.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <glm/glm.hpp>

#include "core/lighting/lights.h"
#include "core/lighting/shading_model.h"

namespace shade {

template <typename T>
using Vec3 = glm::vec<3, T, glm::defaultp>;

/// v / |v|, or zero for a vector with no direction (zero length, NaN or Inf):
/// a point with no normal is lit by emission and ambient only.
template <typename T>
Vec3<T> safe_normalize(const Vec3<T>& v) {
    const T len = glm::length(v);
    return len > T(0) && std::isfinite(len) ? v / len : Vec3<T>(0);
}

/// The equation's four terms kept apart: their sum is the colour, and each is an
/// image of its own (ambient, diffuse, specular, emission AOVs).
template <typename T>
struct LightingTerms {
    Vec3<T> emission{0}, ambient{0}, diffuse{0}, specular{0};
    Vec3<T> sum() const { return emission + ambient + diffuse + specular; }

    // Term by term, each as its own vector expression: the arithmetic of each term
    // is what it would be written out, so images are the same bit for bit.
    LightingTerms& operator+=(const LightingTerms& o) {
        emission += o.emission;
        ambient += o.ambient;
        diffuse += o.diffuse;
        specular += o.specular;
        return *this;
    }
    /// Times a number, or a colour channel by channel.
    template <typename K>
    LightingTerms& operator*=(const K& k) {
        emission *= k;
        ambient *= k;
        diffuse *= k;
        specular *= k;
        return *this;
    }
    friend LightingTerms operator*(T k, const LightingTerms& t) {
        return {k * t.emission, k * t.ambient, k * t.diffuse, k * t.specular};
    }
    friend LightingTerms operator+(LightingTerms a, const LightingTerms& b) { return a += b; }
};

/// The material at one surface point, after vertex colour and texture have
/// modulated ambient and diffuse (GL colour material, AMBIENT_AND_DIFFUSE).
template <typename T>
struct SurfaceMaterial {
    Vec3<T> ambient{0}, diffuse{0}, specular{0}, emission{0};
    T shininess = 0;
};

/// A light ready for shading: colours and directions in T, cosines precomputed.
template <typename T>
struct PreparedLight {
    LightType type = LightType::directional;
    Vec3<T> position{0};
    Vec3<T> to_light{0, 0, 1};  ///< directional: unit vector toward the light
    Vec3<T> spot_direction{0, 0, -1};
    Vec3<T> ambient{0}, diffuse{0}, specular{0};
    Falloff falloff = Falloff::polynomial;
    T constant = 1, linear = 0, quadratic = 0, range = 0;
    SpotShape spot_shape = SpotShape::gl_exponent;
    T spot_exponent = 0;
    T cos_cutoff = -1;  ///< GL: −1 stands for a cut-off of 180 (no cone)
    bool has_cone = false;
    T cos_inner = 1, cos_outer = 0;
    /// Infinite viewer and directional light: h is the same for the whole frame.
    Vec3<T> fixed_half{0, 0, 1};
};

template <typename T>
PreparedLight<T> prepare_light(const Light& light, const Vec3<T>& infinite_view_direction) {
    PreparedLight<T> p;
    p.type = light.type;
    p.position = Vec3<T>(light.position);
    p.to_light = -glm::normalize(Vec3<T>(light.direction));
    p.spot_direction = glm::normalize(Vec3<T>(light.direction));
    p.ambient = Vec3<T>(light.ambient);
    p.diffuse = Vec3<T>(light.diffuse);
    p.specular = Vec3<T>(light.specular);
    p.falloff = light.falloff;
    p.constant = T(light.constant);
    p.linear = T(light.linear);
    p.quadratic = T(light.quadratic);
    p.range = T(light.range);
    p.spot_shape = light.spot_shape;
    p.spot_exponent = T(light.spot_exponent);
    if (light.type == LightType::spot) {
        if (light.spot_shape == SpotShape::gl_exponent) {
            p.has_cone = light.spot_cutoff_deg != 180.0f;
            p.cos_cutoff = p.has_cone ? std::cos(T(light.spot_cutoff_deg) * std::numbers::pi_v<T> / T(180)) : T(-1);
        } else {
            p.has_cone = true;
            p.cos_inner = std::cos(T(light.inner_cone));
            p.cos_outer = std::cos(T(light.outer_cone));
        }
    }
    const Vec3<T> h = p.to_light + infinite_view_direction;
    const T len = glm::length(h);
    p.fixed_half = len > T(0) ? h / len : Vec3<T>(0);
    return p;
}

/// 1/(c + l·d + q·d²) (GL), or the physical 1/d² windowed by the glTF range:
/// clamp(1 − (d/range)⁴, 0, 1)² / d². The distance is floored at 1e-6 (d² at 1e-12)
/// in both, so a light at the shaded point stays finite: 1/c when c > 0, and
/// 1/(l·1e-6 + q·1e-12) when c = 0 (GL would divide by zero there).
inline constexpr double min_light_distance = 1e-6;

template <typename T>
T attenuation(const PreparedLight<T>& light, T d) {
    if (light.type == LightType::directional) return T(1);
    if (light.falloff == Falloff::polynomial) {
        const T df = std::max(d, T(min_light_distance));
        return T(1) / (light.constant + light.linear * df + light.quadratic * df * df);
    }
    T window = T(1);
    if (light.range > T(0)) {
        const T r = d / light.range;
        const T w = std::clamp(T(1) - r * r * r * r, T(0), T(1));
        window = w * w;
    }
    return window / std::max(d * d, T(min_light_distance * min_light_distance));
}

/// GL: max(−l·s, 0)^exponent inside the cut-off cone, else 0 (a 180° cut-off is
/// no cone). glTF: the squared linear ramp from the outer cone to the inner one.
template <typename T>
T spot_factor(const PreparedLight<T>& light, const Vec3<T>& l) {
    if (light.type != LightType::spot || !light.has_cone) return T(1);
    const T c = glm::dot(-l, light.spot_direction);
    if (light.spot_shape == SpotShape::gl_exponent) {
        if (c < light.cos_cutoff) return T(0);
        return light.spot_exponent == T(0) ? T(1) : std::pow(std::max(c, T(0)), light.spot_exponent);
    }
    const T scale = T(1) / std::max(T(1e-3), light.cos_inner - light.cos_outer);
    const T t = std::clamp((c - light.cos_outer) * scale, T(0), T(1));
    return t * t;
}

/// x^e for x in [0, 1], with 0^0 = 1 (GL: shininess 0 gives a constant highlight).
template <typename T>
T specular_power(T x, T exponent) {
    if (exponent == T(0)) return T(1);
    return std::pow(std::max(x, T(0)), exponent);
}

/// spec_k for one light: Phong (reflect), Blinn (half vector, GL's), Blinn with the
/// exponent matched to Phong's highlight (e' = 4e, the lecture), or energy-normalised
/// Blinn ((e+8)/8π). `fixed_half`, when not null, is the frame-constant half vector.
template <typename T>
T specular_term(SpecularModel model, const Vec3<T>& n, const Vec3<T>& l, const Vec3<T>& v, T n_dot_l, T shininess,
                const Vec3<T>* fixed_half) {
    switch (model) {
        case SpecularModel::none:
            return T(0);
        case SpecularModel::phong: {
            const Vec3<T> r = T(2) * n_dot_l * n - l;
            return specular_power(glm::dot(r, v), shininess);
        }
        case SpecularModel::blinn:
        case SpecularModel::blinn_matched:
        case SpecularModel::blinn_normalized: {
            Vec3<T> h;
            if (fixed_half) {
                h = *fixed_half;
            } else {
                const Vec3<T> sum = l + v;
                const T len = glm::length(sum);
                if (!(len > T(0))) return T(0);  // l = −v: no half vector, no highlight
                h = sum / len;
            }
            const T n_dot_h = glm::dot(n, h);
            if (model == SpecularModel::blinn) return specular_power(n_dot_h, shininess);
            if (model == SpecularModel::blinn_matched) return specular_power(n_dot_h, T(4) * shininess);
            return (shininess + T(8)) / (T(8) * std::numbers::pi_v<T>)*specular_power(n_dot_h, shininess);
        }
    }
    return T(0);
}

/// The lights of a frame grouped by type, so the equation loops over each group
/// with code for that type only: no per-light branch on the type.
template <typename T>
struct LightSet {
    std::vector<PreparedLight<T>> directional, point, spot;
    std::size_t size() const { return directional.size() + point.size() + spot.size(); }
};

template <typename T>
LightSet<T> make_light_set(const std::vector<Light>& lights, const Vec3<T>& infinite_view_direction) {
    LightSet<T> set;
    for (const Light& l : lights) {
        auto& group = l.type == LightType::directional ? set.directional
                      : l.type == LightType::point     ? set.point
                                                       : set.spot;
        group.push_back(prepare_light<T>(l, infinite_view_direction));
    }
    return set;
}

/// What the equation needs besides the surface and its lights.
template <typename T>
struct LightingParams {
    Vec3<T> global_ambient{0.2};
    SpecularModel specular = SpecularModel::blinn;
    bool local_viewer = true;
    Vec3<T> eye{0};                   ///< local viewer: v = normalize(eye − p)
    Vec3<T> view_direction{0, 0, 1};  ///< infinite viewer: v, toward the eye
};

/// The equation's choices read at run time (the generic kernel).
struct DynamicLighting {
    SpecularModel model = SpecularModel::blinn;
    bool local = true;
    SpecularModel specular() const { return model; }
    bool local_viewer() const { return local; }
};

/// The same choices fixed at compile time: a kernel specialised for a scene uses
/// this, and every branch on them folds away.
template <SpecularModel Model, bool Local>
struct StaticLighting {
    static constexpr SpecularModel specular() { return Model; }
    static constexpr bool local_viewer() { return Local; }
};

/// One light's share of the equation: atten · spot · (ambient + diffuse + f · specular).
/// The unit vector l from p toward the light, and the light's attenuation × spot factor
/// there (1 for a directional light); false when that factor is 0 (no share at all).
/// Both models' per-light sums start here.
template <LightType Type, typename T>
bool light_at(const PreparedLight<T>& light, const Vec3<T>& p, const Vec3<T>& n, Vec3<T>& l, T& scale) {
    l = light.to_light;
    scale = T(1);
    if constexpr (Type != LightType::directional) {
        const Vec3<T> to_light = light.position - p;
        const T d = glm::length(to_light);
        // A light at the shaded point lights it head-on: the limit from the front.
        l = d > T(0) ? to_light / d : n;
        scale = attenuation(light, d);
        if constexpr (Type == LightType::spot) scale *= spot_factor(light, l);
        if (scale == T(0)) return false;
    }
    return true;
}

template <LightType Type, typename T, typename Options>
void add_light(LightingTerms<T>& out, const PreparedLight<T>& light, const Vec3<T>& p, const Vec3<T>& n,
               const Vec3<T>& v, const SurfaceMaterial<T>& m, const Options& options) {
    Vec3<T> l;
    T scale;
    if (!light_at<Type>(light, p, n, l, scale)) return;
    const T n_dot_l = glm::dot(n, l);
    out.ambient += scale * light.ambient * m.ambient;
    if (n_dot_l > T(0)) {  // GL's f_k: no diffuse and no highlight facing away
        out.diffuse += scale * n_dot_l * light.diffuse * m.diffuse;
        if (options.specular() != SpecularModel::none) {
            const bool fixed_half = Type == LightType::directional && !options.local_viewer();
            const T spec = specular_term(options.specular(), n, l, v, n_dot_l, m.shininess,
                                         fixed_half ? &light.fixed_half : nullptr);
            out.specular += scale * spec * light.specular * m.specular;
        }
    }
}

/// The lighting equation at one surface point, with `ambient_light` as a_global: the
/// config's constant, or an environment's irradiance over π at n (core/lighting/environment.h).
template <typename T, typename Options>
LightingTerms<T> evaluate_lighting(const Vec3<T>& p, const Vec3<T>& n, const SurfaceMaterial<T>& m,
                                   const LightSet<T>& lights, const LightingParams<T>& params, const Options& options,
                                   const Vec3<T>& ambient_light) {
    LightingTerms<T> out;
    out.emission = m.emission;
    out.ambient = ambient_light * m.ambient;
    Vec3<T> v = params.view_direction;
    if (options.specular() != SpecularModel::none && options.local_viewer()) {
        const Vec3<T> to_eye = params.eye - p;
        const T len = glm::length(to_eye);
        v = len > T(0) ? to_eye / len : n;
    }
    for (const auto& light : lights.directional) add_light<LightType::directional>(out, light, p, n, v, m, options);
    for (const auto& light : lights.point) add_light<LightType::point>(out, light, p, n, v, m, options);
    for (const auto& light : lights.spot) add_light<LightType::spot>(out, light, p, n, v, m, options);
    return out;
}

/// The lighting equation at one surface point (a_global the config's constant).
template <typename T, typename Options>
LightingTerms<T> evaluate_lighting(const Vec3<T>& p, const Vec3<T>& n, const SurfaceMaterial<T>& m,
                                   const LightSet<T>& lights, const LightingParams<T>& params, const Options& options) {
    return evaluate_lighting(p, n, m, lights, params, options, params.global_ambient);
}

/// The equation with every choice taken from `params` at run time.
template <typename T>
LightingTerms<T> evaluate_lighting(const Vec3<T>& p, const Vec3<T>& n, const SurfaceMaterial<T>& m,
                                   const LightSet<T>& lights, const LightingParams<T>& params) {
    return evaluate_lighting(p, n, m, lights, params, DynamicLighting{params.specular, params.local_viewer});
}

}  // namespace shade
