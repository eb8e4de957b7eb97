// glTF 2.0's own model beside the lecture's: the metallic-roughness BRDF of the
// specification's Appendix B (and KHR_materials_specular), evaluated for the same
// lights as the classic equation (`shading.brdf: gltf`; docs/lighting.md, "The glTF BRDF"):
//
//   f          = mix(dielectric, metal, metallic)
//   dielectric = (1 − F_d) · base/π  +  F_d · D · V
//   metal      = F_m · D · V
//   F_d = f0·w + (w − f0·w)(1 − v·h)^5   f0 = min(0.04 · specularColor, 1), w = specular
//   F_m = base + (1 − base)(1 − v·h)^5   (Schlick)
//   D   = α² / (π ((n·h)²(α² − 1) + 1)²) (GGX), α = roughness²
//   V   = 0.5 / (n·l √((n·v)²(1 − α²) + α²) + n·v √((n·l)²(1 − α²) + α²))  (height-correlated Smith)
//
//   colour = emission + Σ_k atten_k · spot_k · f · E_k · max(n·l, 0)  (+ the environment)
//
// with E_k the light's colour × intensity (its `diffuse`): its radiometric strength.
// Pure functions, generic over the scalar so a float64 reference exists.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/lighting/environment.h"
#include "core/lighting/materials.h"
#include "core/lighting/shading.h"

namespace shade {

/// glTF's material at one surface point (factors × texels × vertex colour).
template <typename T>
struct PbrSurface {
    Vec3<T> base{1};  ///< linear base colour
    T metallic = 1, roughness = 1;
    Vec3<T> f0{0.04};  ///< the dielectric's reflectance at normal incidence, before the weight
    T specular_weight = 1;
    Vec3<T> emission{0};
    T occlusion = 1;  ///< scales the environment's light only (glTF: indirect light)
};

/// The roughness whose Blinn-Phong exponent (shininess_from_roughness) is `shininess`:
/// how a classic material (one without glTF inputs) enters the glTF BRDF.
inline float roughness_from_shininess(float shininess) {
    return std::sqrt(std::sqrt(2.0f / (std::max(shininess, 0.0f) + 2.0f)));
}

/// GGX's normal distribution for α = roughness² (α² floored at 1e-8, so a mirror's
/// lobe stays finite).
template <typename T>
T ggx_distribution(T n_dot_h, T alpha) {
    const T a2 = std::max(alpha * alpha, T(1e-8));
    // (n·h)²(α² − 1) + 1, written so that it does not cancel to 0 at the peak in float.
    const T d = (T(1) - n_dot_h) * (T(1) + n_dot_h) + n_dot_h * n_dot_h * a2;
    return a2 / (std::numbers::pi_v<T> * d * d);
}

/// The height-correlated Smith visibility, G / (4 n·l n·v), for α = roughness².
template <typename T>
T smith_visibility(T n_dot_l, T n_dot_v, T alpha) {
    const T a2 = alpha * alpha;
    const T gv = n_dot_l * std::sqrt(n_dot_v * n_dot_v * (T(1) - a2) + a2);
    const T gl = n_dot_v * std::sqrt(n_dot_l * n_dot_l * (T(1) - a2) + a2);
    const T sum = gv + gl;
    return sum > T(0) ? T(0.5) / sum : T(0);
}

/// Schlick's Fresnel from f0 to f90.
template <typename T>
Vec3<T> schlick(const Vec3<T>& f0, const Vec3<T>& f90, T v_dot_h) {
    const T m = std::clamp(T(1) - v_dot_h, T(0), T(1));
    const T m2 = m * m;
    return f0 + (f90 - f0) * (m2 * m2 * m);
}

/// f · max(n·l, 0) for one direction to a light, split into its diffuse and specular
/// lobes (they sum to the BRDF times the cosine).
template <typename T>
struct BrdfLobes {
    Vec3<T> diffuse{0}, specular{0};
};

template <typename T>
BrdfLobes<T> gltf_brdf(const Vec3<T>& n, const Vec3<T>& v, const Vec3<T>& l, const PbrSurface<T>& s) {
    BrdfLobes<T> out;
    const T n_dot_l = glm::dot(n, l);
    if (!(n_dot_l > T(0))) return out;
    // A view below the surface (an interpolated normal turned away) is taken at grazing.
    const T n_dot_v = std::max(glm::dot(n, v), T(1e-4));
    const Vec3<T> sum = l + v;
    const T len = glm::length(sum);
    const Vec3<T> h = len > T(0) ? sum / len : n;
    const T n_dot_h = std::max(glm::dot(n, h), T(0)), v_dot_h = std::max(glm::dot(v, h), T(0));
    const T alpha = s.roughness * s.roughness;
    const T lobe = ggx_distribution(n_dot_h, alpha) * smith_visibility(n_dot_l, n_dot_v, alpha);
    const Vec3<T> w(s.specular_weight);
    const Vec3<T> f_dielectric = schlick(glm::min(s.f0, Vec3<T>(1)) * w, w, v_dot_h);
    const Vec3<T> f_metal = schlick(s.base, Vec3<T>(1), v_dot_h);
    const T k = T(1) - s.metallic;
    out.diffuse = k * (Vec3<T>(1) - f_dielectric) * s.base * (n_dot_l / std::numbers::pi_v<T>);
    out.specular = (k * f_dielectric + s.metallic * f_metal) * (lobe * n_dot_l);
    return out;
}

/// glTF's material at a point: factors × texels (white where a slot is empty), as the
/// specification and KHR_materials_specular / _pbrSpecularGlossiness / _unlit say. The
/// caller multiplies the base by the vertex colour. A material without glTF inputs is a
/// dielectric of its diffuse colour and the roughness of its shininess.
inline PbrSurface<float> pbr_surface(const Material& m, const MapTexels& t) {
    PbrSurface<float> s;
    if (!m.gltf) {
        s.base = m.diffuse;
        s.metallic = 0.0f;
        s.roughness = roughness_from_shininess(m.shininess);
        s.emission = m.emission;
        return s;
    }
    const GltfMaterialInputs& in = *m.gltf;
    s.base = glm::vec3(in.base_color * t[MapSlot::base_color]);
    s.emission = in.emissive * glm::vec3(t[MapSlot::emissive]);
    s.occlusion = 1.0f + in.occlusion_strength * (t[MapSlot::occlusion].r - 1.0f);
    switch (in.workflow) {
        case Workflow::unlit:  // the base colour, emitted; nothing reflects
            s.emission = s.base;
            s.base = glm::vec3(0.0f);
            s.metallic = 0.0f;
            s.f0 = glm::vec3(0.0f);
            s.specular_weight = 0.0f;
            break;
        case Workflow::specular_glossiness: {
            const glm::vec4 sg = t[MapSlot::specular_glossiness];
            s.metallic = 0.0f;
            s.f0 = in.specular_color * glm::vec3(sg);
            s.roughness = 1.0f - (1.0f - in.roughness) * sg.a;
            break;
        }
        case Workflow::metallic_roughness:
        default: {
            const glm::vec4 mr = t[MapSlot::metallic_roughness];
            s.metallic = in.metallic * mr.b;
            s.roughness = in.roughness * mr.g;
            s.f0 = 0.04f * in.specular_color * glm::vec3(t[MapSlot::specular_color]);
            s.specular_weight = in.specular_weight * t[MapSlot::specular].a;
            break;
        }
    }
    s.metallic = std::clamp(s.metallic, 0.0f, 1.0f);
    s.roughness = std::clamp(s.roughness, 0.0f, 1.0f);
    return s;
}

/// The environment's light under the glTF BRDF, by the split sum: the dielectric mixes
/// its diffuse light, base · E(n)/π, with the radiance prefiltered about the reflected
/// direction by its Fresnel, F0·A + F90·B at n·v and the roughness; the metal reflects
/// the prefiltered radiance by its own (base·A + B); all times the occlusion.
template <typename T>
Vec3<T> gltf_environment(const Environment& env, const Vec3<T>& n, const Vec3<T>& v, const PbrSurface<T>& s) {
    const T n_dot_v = std::clamp(glm::dot(n, v), T(1e-4), T(1));
    const Vec3<T> r = T(2) * glm::dot(n, v) * n - v;
    const Vec3<T> diffuse = Vec3<T>(env.irradiance_over_pi(glm::vec3(n))) * s.base;
    const Vec3<T> specular = Vec3<T>(env.prefiltered(glm::vec3(r), float(s.roughness)));
    const glm::vec2 ab = env.dfg(float(n_dot_v), float(s.roughness));
    const T a = T(ab.x), b = T(ab.y);
    const Vec3<T> w(s.specular_weight);
    const Vec3<T> f_dielectric = glm::min(s.f0, Vec3<T>(1)) * w * a + w * b;
    const Vec3<T> f_metal = s.base * a + Vec3<T>(b);
    const Vec3<T> dielectric = (Vec3<T>(1) - f_dielectric) * diffuse + f_dielectric * specular;
    const Vec3<T> metal = f_metal * specular;
    return ((T(1) - s.metallic) * dielectric + s.metallic * metal) * s.occlusion;
}

/// One light's share under the glTF BRDF: atten · spot · f · E · max(n·l, 0).
template <LightType Type, typename T>
void add_gltf_light(LightingTerms<T>& out, const PreparedLight<T>& light, const Vec3<T>& p, const Vec3<T>& n,
                    const Vec3<T>& v, const PbrSurface<T>& s) {
    Vec3<T> l;
    T scale;
    if (!light_at<Type>(light, p, n, l, scale)) return;
    const BrdfLobes<T> f = gltf_brdf(n, v, l, s);
    out.diffuse += scale * f.diffuse * light.diffuse;
    out.specular += scale * f.specular * light.diffuse;
}

/// The glTF BRDF at one surface point for every light; v from the surface to the eye.
/// The environment's light is added by the caller (core/lighting/environment.h).
template <typename T>
LightingTerms<T> evaluate_gltf(const Vec3<T>& p, const Vec3<T>& n, const Vec3<T>& v, const PbrSurface<T>& s,
                               const LightSet<T>& lights) {
    LightingTerms<T> out;
    out.emission = s.emission;
    for (const auto& light : lights.directional) add_gltf_light<LightType::directional>(out, light, p, n, v, s);
    for (const auto& light : lights.point) add_gltf_light<LightType::point>(out, light, p, n, v, s);
    for (const auto& light : lights.spot) add_gltf_light<LightType::spot>(out, light, p, n, v, s);
    return out;
}

}  // namespace shade
