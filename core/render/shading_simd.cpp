// Highway compiles the code between HWY_BEFORE_NAMESPACE and HWY_AFTER_NAMESPACE once
// per target (foreach_target.h re-includes this file); HWY_DYNAMIC_DISPATCH picks the
// best one the CPU runs, at the first call.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "core/render/shading_simd.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/contrib/math/math-inl.h>
#include <hwy/highway.h>

#include "core/lighting/shading.h"
#include "core/render/shading_simd.h"

#include <algorithm>
#include <cmath>

HWY_BEFORE_NAMESPACE();
namespace shade {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<float>;
using V = hn::Vec<D>;

struct Vec3V {
    V x, y, z;
};

HWY_INLINE V dot(const Vec3V& a, const Vec3V& b) {
    return hn::MulAdd(a.x, b.x, hn::MulAdd(a.y, b.y, hn::Mul(a.z, b.z)));
}

/// a/|a|, and `fallback` where |a| = 0 (as the scalar code's tests).
HWY_INLINE Vec3V normalize_or(D d, const Vec3V& a, const Vec3V& fallback, V* length = nullptr) {
    const V len = hn::Sqrt(dot(a, a));
    if (length) *length = len;
    const auto nonzero = hn::Gt(len, hn::Zero(d));
    const V inv = hn::Div(hn::Set(d, 1.0f), hn::IfThenElse(nonzero, len, hn::Set(d, 1.0f)));
    return {hn::IfThenElse(nonzero, hn::Mul(a.x, inv), fallback.x),
            hn::IfThenElse(nonzero, hn::Mul(a.y, inv), fallback.y),
            hn::IfThenElse(nonzero, hn::Mul(a.z, inv), fallback.z)};
}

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
        return hn::IfThenElseZero(inside, power(d, hn::Max(c, hn::Zero(d)), hn::Set(d, light.spot_exponent)));
    }
    const float scale = 1.0f / std::max(1e-3f, light.cos_inner - light.cos_outer);
    const V t = hn::Min(hn::Max(hn::Mul(hn::Sub(c, hn::Set(d, light.cos_outer)), hn::Set(d, scale)), hn::Zero(d)),
                        hn::Set(d, 1.0f));
    return hn::Mul(t, t);
}

struct Accumulated {
    V ambient[3], diffuse[3], specular[3];
};

void add_light(D d, const SimdLight& light, const SimdLighting& lighting, const Vec3V& p, const Vec3V& n,
               const Vec3V& v, V exponent, V normalization, Accumulated& acc) {
    Vec3V l{hn::Set(d, light.to_light.x), hn::Set(d, light.to_light.y), hn::Set(d, light.to_light.z)};
    V scale = hn::Set(d, 1.0f);
    const bool directional = light.type == LightType::directional;
    if (!directional) {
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
    for (int c = 0; c < 3; ++c) acc.ambient[c] = hn::MulAdd(scale, hn::Set(d, light.ambient[c]), acc.ambient[c]);
    const V n_dot_l = dot(n, l);
    const auto lit = hn::Gt(n_dot_l, hn::Zero(d));  // GL's f_k
    const V diffuse = hn::IfThenElseZero(lit, hn::Mul(scale, n_dot_l));
    for (int c = 0; c < 3; ++c) acc.diffuse[c] = hn::MulAdd(diffuse, hn::Set(d, light.diffuse[c]), acc.diffuse[c]);
    if (lighting.specular == SpecularModel::none) return;
    V x;
    if (lighting.specular == SpecularModel::phong) {
        const V two_ndl = hn::Add(n_dot_l, n_dot_l);
        const Vec3V r{hn::MulSub(two_ndl, n.x, l.x), hn::MulSub(two_ndl, n.y, l.y), hn::MulSub(two_ndl, n.z, l.z)};
        x = dot(r, v);
    } else if (directional && !lighting.local_viewer) {
        x = dot(n,
                Vec3V{hn::Set(d, light.fixed_half.x), hn::Set(d, light.fixed_half.y), hn::Set(d, light.fixed_half.z)});
    } else {
        const Vec3V sum{hn::Add(l.x, v.x), hn::Add(l.y, v.y), hn::Add(l.z, v.z)};
        const Vec3V zero{hn::Zero(d), hn::Zero(d), hn::Zero(d)};
        x = dot(n, normalize_or(d, sum, zero));  // l = −v: no half vector, no highlight
    }
    const V specular = hn::IfThenElseZero(lit, hn::Mul(hn::Mul(scale, normalization), power(d, x, exponent)));
    for (int c = 0; c < 3; ++c) acc.specular[c] = hn::MulAdd(specular, hn::Set(d, light.specular[c]), acc.specular[c]);
}

/// The equation for one group of lanes: the colour of each point, stored at out[c] + i.
HWY_INLINE void shade_lanes(D d, const Vec3V& p, const Vec3V& n_in, hn::Vec<hn::RebindToSigned<D>> index,
                            const SimdMaterials& materials, const SimdLighting& lighting, float* const out[3],
                            std::size_t i) {
    const Vec3V zero{hn::Zero(d), hn::Zero(d), hn::Zero(d)};
    const Vec3V n = normalize_or(d, n_in, zero);
    Vec3V v{hn::Set(d, lighting.view_direction.x), hn::Set(d, lighting.view_direction.y),
            hn::Set(d, lighting.view_direction.z)};
    if (lighting.specular != SpecularModel::none && lighting.local_viewer) {
        const Vec3V to_eye{hn::Sub(hn::Set(d, lighting.eye.x), p.x), hn::Sub(hn::Set(d, lighting.eye.y), p.y),
                           hn::Sub(hn::Set(d, lighting.eye.z), p.z)};
        v = normalize_or(d, to_eye, n);
    }
    // One material (a tile of one draw, the common case) is broadcast, not gathered:
    // gathers are most of this function's cost.
    const bool one_material = materials.size() == 1;
    const auto material = [&](const std::vector<float>& field) {
        return one_material ? hn::Set(d, field[0]) : hn::GatherIndex(d, field.data(), index);
    };
    const V shininess = material(materials.shininess);
    V exponent = shininess, normalization = hn::Set(d, 1.0f);
    if (lighting.specular == SpecularModel::blinn_matched) exponent = hn::Mul(shininess, hn::Set(d, 4.0f));
    if (lighting.specular == SpecularModel::blinn_normalized) {
        normalization =
            hn::Mul(hn::Add(shininess, hn::Set(d, 8.0f)), hn::Set(d, float(1.0 / (8.0 * 3.14159265358979323846))));
    }
    Accumulated acc;
    for (int c = 0; c < 3; ++c) acc.ambient[c] = acc.diffuse[c] = acc.specular[c] = hn::Zero(d);
    for (const SimdLight& light : lighting.lights) add_light(d, light, lighting, p, n, v, exponent, normalization, acc);
    for (int c = 0; c < 3; ++c) {
        const V ambient = material(materials.ambient[c]);
        const V diffuse = material(materials.diffuse[c]);
        const V specular = material(materials.specular[c]);
        V colour = material(materials.emission[c]);
        colour = hn::MulAdd(hn::Add(hn::Set(d, lighting.global_ambient[c]), acc.ambient[c]), ambient, colour);
        colour = hn::MulAdd(acc.diffuse[c], diffuse, colour);
        colour = hn::MulAdd(acc.specular[c], specular, colour);
        if (lighting.clamp) colour = hn::Min(colour, hn::Set(d, 1.0f));
        hn::StoreU(colour, d, out[c] + i);
    }
}

void ShadePoints(const SimdPoints& points, const SimdMaterials& materials, const SimdLighting& lighting, float* out_r,
                 float* out_g, float* out_b) {
    const D d;
    const hn::RebindToSigned<D> di;
    float* const out[3] = {out_r, out_g, out_b};
    for (std::size_t i = 0; i < points.count; i += hn::Lanes(d)) {
        const Vec3V p{hn::LoadU(d, &points.px[i]), hn::LoadU(d, &points.py[i]), hn::LoadU(d, &points.pz[i])};
        const Vec3V n{hn::LoadU(d, &points.nx[i]), hn::LoadU(d, &points.ny[i]), hn::LoadU(d, &points.nz[i])};
        shade_lanes(d, p, n, hn::LoadU(di, &points.material[i]), materials, lighting, out, i);
    }
}

void ShadeSamples(const SimdSamples& samples, const SimdTriangles& triangles, const SimdMaterials& materials,
                  const SimdLighting& lighting, float* out_r, float* out_g, float* out_b) {
    const D d;
    const hn::RebindToSigned<D> di;
    float* const out[3] = {out_r, out_g, out_b};
    alignas(64) std::int32_t ids[simd_max_lanes];
    for (std::size_t i = 0; i < samples.count; i += hn::Lanes(d)) {
        const auto t = hn::LoadU(di, &samples.triangle[i]);
        // The lanes' triangle data, one triangle at a time: neighbouring samples mostly
        // see a few triangles, and a broadcast and a blend per field and triangle cost
        // far less than a gather per field (gathers were most of this function's time).
        V a[3], b[3], c[3], world[3][3], normal[3][3];
        hn::Store(t, di, ids);
        auto remaining = hn::FirstN(d, hn::Lanes(d));
        for (intptr_t lane; (lane = hn::FindFirstTrue(d, remaining)) >= 0;) {
            const std::size_t id = std::size_t(ids[lane]);
            const auto mine = hn::RebindMask(d, hn::Eq(t, hn::Set(di, ids[lane])));
            const bool first = lane == 0;  // every lane starts with the first lane's triangle
            const auto take = [&](V& v, const std::vector<float>& field) {
                v = first ? hn::Set(d, field[id]) : hn::IfThenElse(mine, hn::Set(d, field[id]), v);
            };
            for (int k = 0; k < 3; ++k) {
                take(a[k], triangles.a[k]), take(b[k], triangles.b[k]), take(c[k], triangles.c[k]);
                for (int j = 0; j < 3; ++j)
                    take(world[k][j], triangles.world[k][j]), take(normal[k][j], triangles.normal[k][j]);
            }
            remaining = hn::AndNot(mine, remaining);
        }
        const V x = hn::LoadU(d, &samples.x[i]), y = hn::LoadU(d, &samples.y[i]);
        // Perspective-correct weights q_k / Σ q, q_k a plane in the tile's own coordinates.
        V q[3];
        for (int k = 0; k < 3; ++k) q[k] = hn::MulAdd(a[k], x, hn::MulAdd(b[k], y, c[k]));
        const V inv = hn::Div(hn::Set(d, 1.0f), hn::Add(q[0], hn::Add(q[1], q[2])));
        for (V& qk : q) qk = hn::Mul(qk, inv);
        Vec3V p{hn::Zero(d), hn::Zero(d), hn::Zero(d)}, n = p;
        for (int k = 0; k < 3; ++k) {
            p.x = hn::MulAdd(q[k], world[k][0], p.x);
            p.y = hn::MulAdd(q[k], world[k][1], p.y);
            p.z = hn::MulAdd(q[k], world[k][2], p.z);
            n.x = hn::MulAdd(q[k], normal[k][0], n.x);
            n.y = hn::MulAdd(q[k], normal[k][1], n.y);
            n.z = hn::MulAdd(q[k], normal[k][2], n.z);
        }
        const auto material = materials.size() == 1 ? hn::Zero(di) : hn::GatherIndex(di, triangles.material.data(), t);
        shade_lanes(d, p, n, material, materials, lighting, out, i);
    }
}

std::size_t CollectVisible(const std::int32_t* owners, int width, float y, float* xs, float* ys, std::int32_t* ids) {
    const hn::ScalableTag<std::int32_t> di;
    const hn::Rebind<float, decltype(di)> df;
    const int lanes = int(hn::Lanes(di));
    std::size_t count = 0;
    for (int x = 0; x < width; x += lanes) {
        const auto owner = hn::LoadU(di, owners + x);
        const auto seen = hn::And(hn::Gt(owner, hn::Set(di, -1)), hn::FirstN(di, std::size_t(width - x)));
        if (hn::AllFalse(di, seen)) continue;
        hn::CompressStore(owner, seen, di, ids + count);
        hn::CompressStore(hn::Add(hn::Iota(df, float(x)), hn::Set(df, 0.5f)), hn::RebindMask(df, seen), df, xs + count);
        hn::StoreU(hn::Set(df, y), df, ys + count);
        count += hn::CountTrue(di, seen);
    }
    return count;
}

bool AnyNonFinite(const float* values, std::size_t count) {
    const D d;
    const hn::RebindToUnsigned<D> du;
    const auto exponent = hn::Set(du, 0x7f800000u);
    auto any = hn::Zero(du);
    std::size_t i = 0;
    // An exponent of all ones is Inf or NaN: (bits & exponent) + one exponent step
    // carries into the sign bit exactly then.
    for (; i + hn::Lanes(d) <= count; i += hn::Lanes(d)) {
        any = hn::Or(any,
                     hn::Add(hn::And(hn::BitCast(du, hn::LoadU(d, values + i)), exponent), hn::Set(du, 0x00800000u)));
    }
    bool tail = false;
    for (; i < count; ++i) tail |= !std::isfinite(values[i]);
    return tail || !hn::AllFalse(du, hn::Ne(hn::And(any, hn::Set(du, 0x80000000u)), hn::Zero(du)));
}

void PowArrays(const float* x, const float* e, float* out, std::size_t count) {
    const D d;
    for (std::size_t i = 0; i < count; i += hn::Lanes(d))
        hn::StoreU(power(d, hn::LoadU(d, x + i), hn::LoadU(d, e + i)), d, out + i);
}

}  // namespace HWY_NAMESPACE
}  // namespace shade
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace shade {

HWY_EXPORT(ShadePoints);
HWY_EXPORT(ShadeSamples);
HWY_EXPORT(PowArrays);
HWY_EXPORT(AnyNonFinite);
HWY_EXPORT(CollectVisible);

std::size_t collect_visible(const std::int32_t* owners, int width, float y, float* xs, float* ys, std::int32_t* ids) {
    return HWY_DYNAMIC_DISPATCH(CollectVisible)(owners, width, y, xs, ys, ids);
}

bool any_non_finite(const float* values, std::size_t count) {
    return HWY_DYNAMIC_DISPATCH(AnyNonFinite)(values, count);
}

void simd_pow(const float* x, const float* e, float* out, std::size_t count) {
    HWY_DYNAMIC_DISPATCH(PowArrays)(x, e, out, count);
}

std::int32_t SimdTriangles::push(const double (&plane_a)[3], const double (&plane_b)[3], const double (&plane_c)[3],
                                 const glm::vec3 (&w)[3], const glm::vec3 (&n)[3], std::int32_t m) {
    if (count == material.size()) {
        const std::size_t grown = std::max<std::size_t>(64, 2 * count);
        for (int k = 0; k < 3; ++k) {
            a[k].resize(grown), b[k].resize(grown), c[k].resize(grown);
            for (int j = 0; j < 3; ++j) world[k][j].resize(grown), normal[k][j].resize(grown);
        }
        material.resize(grown);
    }
    // The planes are scaled so that the largest |c| is 1: q's common factor cancels in
    // the weights, and float keeps its range whatever 1/w was.
    double scale = 0.0;
    for (int k = 0; k < 3; ++k)
        scale = std::max({scale, std::abs(plane_a[k]), std::abs(plane_b[k]), std::abs(plane_c[k])});
    const double inv = scale > 0.0 ? 1.0 / scale : 1.0;
    const std::size_t i = count++;
    for (int k = 0; k < 3; ++k) {
        a[k][i] = float(plane_a[k] * inv), b[k][i] = float(plane_b[k] * inv), c[k][i] = float(plane_c[k] * inv);
        for (int j = 0; j < 3; ++j) world[k][j][i] = w[k][j], normal[k][j][i] = n[k][j];
    }
    material[i] = m;
    return std::int32_t(i);
}

void shade_samples(const SimdSamples& samples, const SimdTriangles& triangles, const SimdMaterials& materials,
                   const SimdLighting& lighting, float* r, float* g, float* b) {
    HWY_DYNAMIC_DISPATCH(ShadeSamples)(samples, triangles, materials, lighting, r, g, b);
}

void SimdPoints::push(const glm::vec3& p, const glm::vec3& n, std::int32_t m) {
    px.push_back(p.x), py.push_back(p.y), pz.push_back(p.z);
    nx.push_back(n.x), ny.push_back(n.y), nz.push_back(n.z);
    material.push_back(m);
    count = px.size();
}

void SimdPoints::pad() {
    count = px.size();
    if (count == 0) return;
    while (px.size() % simd_max_lanes != 0) {
        px.push_back(px.back()), py.push_back(py.back()), pz.push_back(pz.back());
        nx.push_back(nx.back()), ny.push_back(ny.back()), nz.push_back(nz.back());
        material.push_back(material.back());
    }
}

void SimdMaterials::clear() {
    for (int c = 0; c < 3; ++c) ambient[c].clear(), diffuse[c].clear(), specular[c].clear(), emission[c].clear();
    shininess.clear();
}

std::int32_t SimdMaterials::push(const glm::vec3& a, const glm::vec3& d, const glm::vec3& s, const glm::vec3& e,
                                 float shine) {
    for (int c = 0; c < 3; ++c) {
        ambient[c].push_back(a[c]);
        diffuse[c].push_back(d[c]);
        specular[c].push_back(s[c]);
        emission[c].push_back(e[c]);
    }
    shininess.push_back(shine);
    return std::int32_t(shininess.size() - 1);
}

void shade_points(const SimdPoints& points, const SimdMaterials& materials, const SimdLighting& lighting, float* r,
                  float* g, float* b) {
    HWY_DYNAMIC_DISPATCH(ShadePoints)(points, materials, lighting, r, g, b);
}

void shade_points_scalar(const SimdPoints& points, const SimdMaterials& materials, const SimdLighting& lighting,
                         float* r, float* g, float* b) {
    LightingParams<float> params;
    params.global_ambient = lighting.global_ambient;
    params.specular = lighting.specular;
    params.local_viewer = lighting.local_viewer;
    params.eye = lighting.eye;
    params.view_direction = lighting.view_direction;
    LightSet<float> set;
    for (const SimdLight& l : lighting.lights) {
        (l.type == LightType::directional ? set.directional
         : l.type == LightType::point     ? set.point
                                          : set.spot)
            .push_back(l);
    }
    for (std::size_t i = 0; i < points.count; ++i) {
        const std::size_t k = std::size_t(points.material[i]);
        SurfaceMaterial<float> m;
        m.ambient = {materials.ambient[0][k], materials.ambient[1][k], materials.ambient[2][k]};
        m.diffuse = {materials.diffuse[0][k], materials.diffuse[1][k], materials.diffuse[2][k]};
        m.specular = {materials.specular[0][k], materials.specular[1][k], materials.specular[2][k]};
        m.emission = {materials.emission[0][k], materials.emission[1][k], materials.emission[2][k]};
        m.shininess = materials.shininess[k];
        glm::vec3 n(points.nx[i], points.ny[i], points.nz[i]);
        const float len = glm::length(n);
        n = len > 0.0f ? n / len : glm::vec3(0.0f);
        glm::vec3 c = evaluate_lighting(glm::vec3(points.px[i], points.py[i], points.pz[i]), n, m, set, params).sum();
        if (lighting.clamp) c = glm::min(c, glm::vec3(1.0f));
        r[i] = c.r, g[i] = c.g, b[i] = c.b;
    }
}

std::string simd_target() {
    // The target HWY_DYNAMIC_DISPATCH uses: the best of those compiled in and supported.
    const std::vector<std::int64_t> targets = simd_targets_available();
    return targets.empty() ? "scalar" : simd_target_name(targets.front());
}

std::vector<std::int64_t> simd_targets_available() { return hwy::SupportedAndGeneratedTargets(); }

std::string simd_target_name(std::int64_t target) { return hwy::TargetName(target); }

void use_simd_target(std::int64_t target) {
    hwy::SetSupportedTargetsForTest(target);
    hwy::GetChosenTarget().Update(hwy::SupportedTargets());
}

}  // namespace shade
#endif  // HWY_ONCE
