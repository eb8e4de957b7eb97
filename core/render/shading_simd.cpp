// Highway compiles the code between HWY_BEFORE_NAMESPACE and HWY_AFTER_NAMESPACE once
// per target (foreach_target.h re-includes this file); HWY_DYNAMIC_DISPATCH picks the
// best one the CPU runs, at the first call.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "core/render/shading_simd.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/contrib/math/math-inl.h>
#include <hwy/highway.h>

#include "core/render/environment_lanes-inl.h"
#include "core/render/lanes-inl.h"
#include "core/render/light_lanes-inl.h"

#include "core/lighting/shading.h"
#include "core/render/shading_simd.h"

#include <algorithm>
#include <cmath>

HWY_BEFORE_NAMESPACE();
namespace shade {
namespace HWY_NAMESPACE {

/// The lights' sums of the lecture's equation, per channel: Σ atten·spot times each of
/// the light's colours, times n·l for diffuse and the highlight's power for specular.
struct Accumulated {
    V ambient[3], diffuse[3], specular[3];
};

/// One light's terms added to the sums, as add_light of core/lighting/shading.h; the
/// terms a vector's lanes all hold at +0 are not added (SimdLighting::finite_colours).
HWY_INLINE void add_light(D d, const SimdLight& light, const SimdLighting& lighting, const Vec3V& p, const Vec3V& n,
                          const Vec3V& v, V exponent, V normalization, Accumulated& acc) {
    const bool directional = light.type == LightType::directional;
    Vec3V l;
    V scale;
    light_at(d, light, p, n, l, scale);
    // Reaching no lane (outside its cone, past its range), each term it adds is +0.
    if (!directional && lighting.finite_colours && hn::AllTrue(d, hn::Eq(scale, hn::Zero(d)))) return;
    for (int c = 0; c < 3; ++c) acc.ambient[c] = hn::MulAdd(scale, hn::Set(d, light.ambient[c]), acc.ambient[c]);
    const V n_dot_l = dot(n, l);
    const auto lit = hn::Gt(n_dot_l, hn::Zero(d));  // GL's f_k
    const V diffuse = hn::IfThenElseZero(lit, hn::Mul(scale, n_dot_l));
    for (int c = 0; c < 3; ++c) acc.diffuse[c] = hn::MulAdd(diffuse, hn::Set(d, light.diffuse[c]), acc.diffuse[c]);
    if (lighting.specular == SpecularModel::none) return;
    // No lane lit: each lane's specular term is +0 (SimdLighting::finite_colours).
    if (lighting.finite_colours && hn::AllFalse(d, lit)) return;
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

/// core/lighting/brdf.h's model for one group of lanes: every light's two lobes and the
/// environment's split sum.
HWY_INLINE void shade_lanes_gltf(D d, const Vec3V& p, const Vec3V& n_in, VI index, const SimdMaterials& materials,
                                 const SimdLighting& lighting, float* const out[3], std::size_t i) {
    const Vec3V zero{hn::Zero(d), hn::Zero(d), hn::Zero(d)};
    const Vec3V n = normalize_or(d, n_in, zero);
    const Vec3V view = view_direction(d, lighting);
    const Vec3V v = lighting.orthographic ? view : toward_eye(d, lighting, p, view);
    const auto material = material_fields(d, materials, index, i);
    V base[3], f0[3], emission[3];
    for (int c = 0; c < 3; ++c) {
        base[c] = material(materials.base[c]);
        emission[c] = material(materials.emission[c]);
    }
    const V metallic = material(materials.metallic), roughness = material(materials.roughness);
    const V weight = material(materials.specular_weight);
    for (int c = 0; c < 3; ++c) f0[c] = hn::Mul(hn::Min(material(materials.f0[c]), hn::Set(d, 1.0f)), weight);
    const V k = hn::Sub(hn::Set(d, 1.0f), metallic);
    const V alpha = hn::Mul(roughness, roughness), a2 = hn::Mul(alpha, alpha);
    const V a2_floor = hn::Max(a2, hn::Set(d, 1e-8f)), one_minus_a2 = hn::Sub(hn::Set(d, 1.0f), a2);
    const V raw_n_dot_v = dot(n, v);
    const V n_dot_v = hn::Max(raw_n_dot_v, hn::Set(d, 1e-4f));
    V diffuse[3], specular[3];
    for (int c = 0; c < 3; ++c) diffuse[c] = specular[c] = hn::Zero(d);
    for (const SimdLight& light : lighting.lights) {
        Vec3V l;
        V scale;
        light_at(d, light, p, n, l, scale);
        const V n_dot_l = dot(n, l);
        const auto lit = hn::Gt(n_dot_l, hn::Zero(d));
        const Vec3V h = normalize_or(d, Vec3V{hn::Add(l.x, v.x), hn::Add(l.y, v.y), hn::Add(l.z, v.z)}, n);
        const V n_dot_h = hn::Max(dot(n, h), hn::Zero(d)), v_dot_h = hn::Max(dot(v, h), hn::Zero(d));
        // GGX D and the height-correlated Smith V, as core/lighting/brdf.h writes them.
        const V dd = hn::MulAdd(hn::Mul(n_dot_h, n_dot_h), a2_floor,
                                hn::Mul(hn::Sub(hn::Set(d, 1.0f), n_dot_h), hn::Add(hn::Set(d, 1.0f), n_dot_h)));
        const V distribution = hn::Div(a2_floor, hn::Mul(hn::Set(d, simd_pi), hn::Mul(dd, dd)));
        const V gv = hn::Mul(n_dot_l, hn::Sqrt(hn::MulAdd(hn::Mul(n_dot_v, n_dot_v), one_minus_a2, a2)));
        const V gl = hn::Mul(n_dot_v, hn::Sqrt(hn::MulAdd(hn::Mul(n_dot_l, n_dot_l), one_minus_a2, a2)));
        const V sum = hn::Add(gv, gl);
        const auto positive = hn::Gt(sum, hn::Zero(d));
        const V visibility =
            hn::IfThenElseZero(positive, hn::Div(hn::Set(d, 0.5f), hn::IfThenElse(positive, sum, hn::Set(d, 1.0f))));
        const V lobe = hn::Mul(hn::Mul(distribution, visibility), n_dot_l);
        const V m = hn::Min(hn::Max(hn::Sub(hn::Set(d, 1.0f), v_dot_h), hn::Zero(d)), hn::Set(d, 1.0f));
        const V m2 = hn::Mul(m, m), m5 = hn::Mul(hn::Mul(m2, m2), m);
        const V lambert = hn::Mul(n_dot_l, hn::Set(d, 1.0f / simd_pi));
        for (int c = 0; c < 3; ++c) {
            const V f_dielectric = hn::MulAdd(hn::Sub(weight, f0[c]), m5, f0[c]);
            const V f_metal = hn::MulAdd(hn::Sub(hn::Set(d, 1.0f), base[c]), m5, base[c]);
            const V strength = hn::IfThenElseZero(lit, hn::Mul(scale, hn::Set(d, light.diffuse[c])));
            const V diff = hn::Mul(hn::Mul(k, hn::Sub(hn::Set(d, 1.0f), f_dielectric)), hn::Mul(base[c], lambert));
            const V spec = hn::Mul(hn::MulAdd(k, f_dielectric, hn::Mul(metallic, f_metal)), lobe);
            diffuse[c] = hn::MulAdd(strength, diff, diffuse[c]);
            specular[c] = hn::MulAdd(strength, spec, specular[c]);
        }
    }
    V environment[3] = {hn::Zero(d), hn::Zero(d), hn::Zero(d)};
    if (lighting.environment) {
        const Environment& env = *lighting.environment;
        V irradiance[3], radiance[3], a, b;
        env_irradiance(d, env, n, irradiance);
        const V two_nv = hn::Add(raw_n_dot_v, raw_n_dot_v);
        const Vec3V r{hn::MulSub(two_nv, n.x, v.x), hn::MulSub(two_nv, n.y, v.y), hn::MulSub(two_nv, n.z, v.z)};
        env_prefiltered(d, env, r, roughness, radiance);
        env_dfg(d, env, hn::Min(n_dot_v, hn::Set(d, 1.0f)), roughness, a, b);
        const V occlusion = material(materials.occlusion);
        for (int c = 0; c < 3; ++c) {
            const V fs_dielectric = hn::MulAdd(f0[c], a, hn::Mul(weight, b));
            const V fs_metal = hn::MulAdd(base[c], a, b);
            const V dielectric = hn::MulAdd(hn::Sub(hn::Set(d, 1.0f), fs_dielectric), hn::Mul(irradiance[c], base[c]),
                                            hn::Mul(fs_dielectric, radiance[c]));
            const V metal = hn::Mul(fs_metal, radiance[c]);
            environment[c] = hn::Mul(hn::MulAdd(k, dielectric, hn::Mul(metallic, metal)), occlusion);
        }
    }
    for (int c = 0; c < 3; ++c) {
        const V colour = hn::Add(hn::Add(emission[c], environment[c]), hn::Add(diffuse[c], specular[c]));
        hn::StoreU(colour, d, out[c] + i);
    }
}

/// The equation for one group of lanes: the colour of each point, stored at out[c] + i.
HWY_INLINE void shade_lanes(D d, const Vec3V& p, const Vec3V& n_in, hn::Vec<hn::RebindToSigned<D>> index,
                            const SimdMaterials& materials, const SimdLighting& lighting, float* const out[3],
                            std::size_t i) {
    if (lighting.brdf == Brdf::gltf) return shade_lanes_gltf(d, p, n_in, index, materials, lighting, out, i);
    const Vec3V zero{hn::Zero(d), hn::Zero(d), hn::Zero(d)};
    const Vec3V n = normalize_or(d, n_in, zero);
    const bool local = lighting.specular != SpecularModel::none && lighting.local_viewer;
    const Vec3V v = local ? toward_eye(d, lighting, p, n) : view_direction(d, lighting);
    const auto material = material_fields(d, materials, index, i);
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
    // a_global: the config's constant, or the environment's irradiance over π at n.
    V ambient_light[3];
    if (lighting.environment) {
        env_irradiance(d, *lighting.environment, n, ambient_light);
    } else {
        for (int c = 0; c < 3; ++c) ambient_light[c] = hn::Set(d, lighting.global_ambient[c]);
    }
    for (int c = 0; c < 3; ++c) {
        const V ambient = material(materials.ambient[c]);
        const V diffuse = material(materials.diffuse[c]);
        const V specular = material(materials.specular[c]);
        V colour = material(materials.emission[c]);
        colour = hn::MulAdd(hn::Add(ambient_light[c], acc.ambient[c]), ambient, colour);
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
        V a[3], b[3], c[3], world[3][3], normal[3][3];
        fetch_triangle_fields(d, t, ids, [&](const auto& take) {
            for (int k = 0; k < 3; ++k) {
                take(a[k], triangles.a[k]), take(b[k], triangles.b[k]), take(c[k], triangles.c[k]);
                for (int j = 0; j < 3; ++j)
                    take(world[k][j], triangles.world[k][j]), take(normal[k][j], triangles.normal[k][j]);
            }
        });
        V q[3];  // the planes are in the tile's own coordinates
        plane_weights(a, b, c, hn::LoadU(d, &samples.x[i]), hn::LoadU(d, &samples.y[i]), q);
        Vec3V p{hn::Zero(d), hn::Zero(d), hn::Zero(d)}, n = p;
        for (int k = 0; k < 3; ++k) {
            p.x = hn::MulAdd(q[k], world[k][0], p.x);
            p.y = hn::MulAdd(q[k], world[k][1], p.y);
            p.z = hn::MulAdd(q[k], world[k][2], p.z);
            n.x = hn::MulAdd(q[k], normal[k][0], n.x);
            n.y = hn::MulAdd(q[k], normal[k][1], n.y);
            n.z = hn::MulAdd(q[k], normal[k][2], n.z);
        }
        const auto material = materials.size() == 1 || materials.per_point
                                  ? hn::Zero(di)
                                  : hn::GatherIndex(di, triangles.material.data(), t);
        shade_lanes(d, p, n, material, materials, lighting, out, i);
    }
}

void ShadeVertexLit(const SimdSamples& samples, const SimdColourTriangles& triangles, bool clamp, float* out_r,
                    float* out_g, float* out_b) {
    const D d;
    const hn::RebindToSigned<D> di;
    float* const out[3] = {out_r, out_g, out_b};
    alignas(64) std::int32_t ids[simd_max_lanes];
    for (std::size_t i = 0; i < samples.count; i += hn::Lanes(d)) {
        const auto t = hn::LoadU(di, &samples.triangle[i]);
        V a[3], b[3], c[3], colour[3][3];
        fetch_triangle_fields(d, t, ids, [&](const auto& take) {
            for (int k = 0; k < 3; ++k) {
                take(a[k], triangles.a[k]), take(b[k], triangles.b[k]), take(c[k], triangles.c[k]);
                for (int j = 0; j < 3; ++j) take(colour[k][j], triangles.colour[k][j]);
            }
        });
        const V x = hn::LoadU(d, &samples.x[i]), y = hn::LoadU(d, &samples.y[i]);
        V q[3];
        for (int k = 0; k < 3; ++k) q[k] = hn::MulAdd(a[k], x, hn::MulAdd(b[k], y, c[k]));
        const V inv = hn::Div(hn::Set(d, 1.0f), hn::Add(q[0], hn::Add(q[1], q[2])));
        for (int j = 0; j < 3; ++j) {
            V v = hn::Mul(q[0], colour[0][j]);
            v = hn::MulAdd(q[1], colour[1][j], v);
            v = hn::Mul(hn::MulAdd(q[2], colour[2][j], v), inv);
            if (clamp) v = hn::Min(v, hn::Set(d, 1.0f));
            hn::StoreU(v, d, out[j] + i);
        }
    }
}

void ShadeFlat(const SimdSamples& samples, const SimdColourTriangles& triangles, bool clamp, float* out_r, float* out_g,
               float* out_b) {
    const D d;
    const hn::RebindToSigned<D> di;
    float* const out[3] = {out_r, out_g, out_b};
    alignas(64) std::int32_t ids[simd_max_lanes];
    for (std::size_t i = 0; i < samples.count; i += hn::Lanes(d)) {
        V colour[3];
        fetch_triangle_fields(d, hn::LoadU(di, &samples.triangle[i]), ids, [&](const auto& take) {
            for (int j = 0; j < 3; ++j) take(colour[j], triangles.colour[0][j]);
        });
        for (int j = 0; j < 3; ++j) hn::StoreU(clamp ? hn::Min(colour[j], hn::Set(d, 1.0f)) : colour[j], d, out[j] + i);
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

void NumberSamples(std::int32_t* ids, std::size_t count, std::int32_t* slot_of, std::vector<std::int32_t>& seen) {
    const hn::ScalableTag<std::int32_t> di;
    const std::size_t lanes = hn::Lanes(di);
    for (std::size_t k = 0; k < count; k += lanes) {
        const auto valid = hn::FirstN(di, count - k);
        // Past count, the first id stands in (the gather reads only valid indices).
        const auto id = hn::IfThenElse(valid, hn::LoadU(di, ids + k), hn::Set(di, ids[k]));
        const auto slot = hn::GatherIndex(di, slot_of, id);
        if (hn::AllFalse(di, hn::And(valid, hn::Lt(slot, hn::Zero(di))))) {
            hn::StoreU(slot, di, ids + k);
            continue;
        }
        // Triangles seen for the first time, numbered in sample order (a lane can repeat
        // an id an earlier lane just numbered): this vector one lane at a time.
        for (std::size_t j = 0; j < std::min(lanes, count - k); ++j) {
            const std::int32_t id_j = ids[k + j];
            std::int32_t& s = slot_of[std::size_t(id_j)];
            if (s < 0) {
                s = std::int32_t(seen.size());
                seen.push_back(id_j);
            }
            ids[k + j] = s;
        }
    }
}

std::size_t CollectVisibleSamples(const std::int32_t* owners, std::size_t entries, const SampleEntries& entry, float y,
                                  std::int32_t pixel_row, float* xs, float* ys, std::int32_t* ids,
                                  std::int32_t* pixels) {
    const hn::ScalableTag<std::int32_t> di;
    const hn::Rebind<float, decltype(di)> df;
    const std::size_t lanes = hn::Lanes(di);
    const auto row_y = hn::Set(df, y);
    const auto row_pixel = hn::Set(di, pixel_row);
    std::size_t count = 0;
    for (std::size_t k = 0; k < entries; k += lanes) {
        const auto owner = hn::LoadU(di, owners + k);
        const auto seen = hn::And(hn::Gt(owner, hn::Set(di, -1)), hn::FirstN(di, entries - k));
        if (hn::AllFalse(di, seen)) continue;
        const auto seen_f = hn::RebindMask(df, seen);
        hn::CompressStore(owner, seen, di, ids + count);
        hn::CompressStore(hn::LoadU(df, entry.x.data() + k), seen_f, df, xs + count);
        hn::CompressStore(hn::Add(hn::LoadU(df, entry.y.data() + k), row_y), seen_f, df, ys + count);
        hn::CompressStore(hn::Add(hn::LoadU(di, entry.pixel.data() + k), row_pixel), seen, di, pixels + count);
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
HWY_EXPORT(ShadeVertexLit);
HWY_EXPORT(ShadeFlat);
HWY_EXPORT(PowArrays);
HWY_EXPORT(AnyNonFinite);
HWY_EXPORT(CollectVisible);
HWY_EXPORT(NumberSamples);
HWY_EXPORT(CollectVisibleSamples);

std::size_t collect_visible(const std::int32_t* owners, int width, float y, float* xs, float* ys, std::int32_t* ids) {
    return HWY_DYNAMIC_DISPATCH(CollectVisible)(owners, width, y, xs, ys, ids);
}

void number_samples(std::int32_t* ids, std::size_t count, std::int32_t* slot_of, std::vector<std::int32_t>& seen) {
    HWY_DYNAMIC_DISPATCH(NumberSamples)(ids, count, slot_of, seen);
}

std::size_t collect_visible_samples(const std::int32_t* owners, std::size_t entries, const SampleEntries& entry,
                                    float y, std::int32_t pixel_row, float* xs, float* ys, std::int32_t* ids,
                                    std::int32_t* pixels) {
    return HWY_DYNAMIC_DISPATCH(CollectVisibleSamples)(owners, entries, entry, y, pixel_row, xs, ys, ids, pixels);
}

void SampleEntries::prepare(int samples, const float* offset_x, const float* offset_y) {
    if (samples == samples_ && std::equal(offset_x, offset_x + samples, x.begin() + 0) &&
        std::equal(offset_y, offset_y + samples, y.begin() + 0))
        return;  // the frame's pattern, laid out already
    samples_ = samples;
    const std::size_t entries = std::size_t(tile_width) * std::size_t(samples);
    x.assign(entries + simd_max_lanes, 0.0f), y.assign(entries + simd_max_lanes, 0.0f);
    pixel.assign(entries + simd_max_lanes, 0);
    for (std::size_t k = 0; k < entries; ++k) {
        const std::size_t dx = k / std::size_t(samples), s = k % std::size_t(samples);
        x[k] = float(dx) + offset_x[s];
        y[k] = offset_y[s];
        pixel[k] = std::int32_t(dx);
    }
}

bool any_non_finite(const float* values, std::size_t count) {
    return HWY_DYNAMIC_DISPATCH(AnyNonFinite)(values, count);
}

void simd_pow(const float* x, const float* e, float* out, std::size_t count) {
    HWY_DYNAMIC_DISPATCH(PowArrays)(x, e, out, count);
}

namespace {

/// Room for one more triangle and the lookups' padding after it: the arrays only grow,
/// so a tile's pushes are plain stores.
template <typename Each>
void grow_for(std::size_t count, std::size_t capacity, Each&& resize_each) {
    if (count + lane_table_padding >= capacity) resize_each(grown_rows(count));
}

}  // namespace

void SimdTriangles::set_count(std::size_t n) {
    if (n + lane_table_padding >= material.size()) {
        const std::size_t grown = grown_rows(n);
        for (int k = 0; k < 3; ++k) {
            a[k].resize(grown), b[k].resize(grown), c[k].resize(grown);
            for (int j = 0; j < 3; ++j) world[k][j].resize(grown), normal[k][j].resize(grown);
        }
        material.resize(grown);
    }
    count = n;
}

std::int32_t SimdTriangles::push(const glm::vec3 (&w)[3], const glm::vec3 (&n)[3], std::int32_t m) {
    set_count(count);  // room for one more
    const std::size_t i = count++;
    for (int k = 0; k < 3; ++k) {
        for (int j = 0; j < 3; ++j) world[k][j][i] = w[k][j], normal[k][j][i] = n[k][j];
    }
    material[i] = m;
    return std::int32_t(i);
}

std::int32_t SimdColourTriangles::push(const glm::vec3 (&vertex_colour)[3]) {
    grow_for(count, a[0].size(), [&](std::size_t grown) {
        for (int k = 0; k < 3; ++k) {
            a[k].resize(grown), b[k].resize(grown), c[k].resize(grown);
            for (int j = 0; j < 3; ++j) colour[k][j].resize(grown);
        }
    });
    const std::size_t i = count++;
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j) colour[k][j][i] = vertex_colour[k][j];
    return std::int32_t(i);
}

void shade_samples(const SimdSamples& samples, const SimdTriangles& triangles, const SimdMaterials& materials,
                   const SimdLighting& lighting, float* r, float* g, float* b) {
    HWY_DYNAMIC_DISPATCH(ShadeSamples)(samples, triangles, materials, lighting, r, g, b);
}

void shade_vertex_lit_samples(const SimdSamples& samples, const SimdColourTriangles& triangles, bool clamp, float* r,
                              float* g, float* b) {
    HWY_DYNAMIC_DISPATCH(ShadeVertexLit)(samples, triangles, clamp, r, g, b);
}

void shade_flat_samples(const SimdSamples& samples, const SimdColourTriangles& triangles, bool clamp, float* r,
                        float* g, float* b) {
    HWY_DYNAMIC_DISPATCH(ShadeFlat)(samples, triangles, clamp, r, g, b);
}

std::int32_t SimdColourTriangles::push_flat(const glm::vec3& face) {
    grow_for(count, colour[0][0].size(), [&](std::size_t grown) {
        for (int j = 0; j < 3; ++j) colour[0][j].resize(grown);
    });
    const std::size_t i = count++;
    for (int j = 0; j < 3; ++j) colour[0][j][i] = face[j];
    return std::int32_t(i);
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
    for (int c = 0; c < 3; ++c) {
        ambient[c].clear(), diffuse[c].clear(), specular[c].clear(), emission[c].clear();
        base[c].clear(), f0[c].clear();
    }
    shininess.clear(), metallic.clear(), roughness.clear(), specular_weight.clear(), occlusion.clear();
}

std::int32_t SimdMaterials::push(const glm::vec3& a, const glm::vec3& d, const glm::vec3& s, const glm::vec3& e,
                                 float shine, const PbrSurface<float>& pbr) {
    for (int c = 0; c < 3; ++c) {
        ambient[c].push_back(a[c]);
        diffuse[c].push_back(d[c]);
        specular[c].push_back(s[c]);
        emission[c].push_back(e[c]);
        base[c].push_back(pbr.base[c]);
        f0[c].push_back(pbr.f0[c]);
    }
    metallic.push_back(pbr.metallic);
    roughness.push_back(pbr.roughness);
    specular_weight.push_back(pbr.specular_weight);
    occlusion.push_back(pbr.occlusion);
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
        const std::size_t k = materials.per_point ? i : std::size_t(points.material[i]);
        SurfaceMaterial<float> m;
        m.ambient = {materials.ambient[0][k], materials.ambient[1][k], materials.ambient[2][k]};
        m.diffuse = {materials.diffuse[0][k], materials.diffuse[1][k], materials.diffuse[2][k]};
        m.specular = {materials.specular[0][k], materials.specular[1][k], materials.specular[2][k]};
        m.emission = {materials.emission[0][k], materials.emission[1][k], materials.emission[2][k]};
        m.shininess = materials.shininess[k];
        glm::vec3 n(points.nx[i], points.ny[i], points.nz[i]);
        const float len = glm::length(n);
        n = len > 0.0f ? n / len : glm::vec3(0.0f);
        const glm::vec3 p(points.px[i], points.py[i], points.pz[i]);
        glm::vec3 c;
        if (lighting.brdf == Brdf::gltf) {
            PbrSurface<float> s;
            s.base = {materials.base[0][k], materials.base[1][k], materials.base[2][k]};
            s.f0 = {materials.f0[0][k], materials.f0[1][k], materials.f0[2][k]};
            s.metallic = materials.metallic[k];
            s.roughness = materials.roughness[k];
            s.specular_weight = materials.specular_weight[k];
            s.occlusion = materials.occlusion[k];
            s.emission = m.emission;
            const glm::vec3 to_eye = lighting.eye - p;
            const glm::vec3 v =
                !lighting.orthographic && glm::length(to_eye) > 0.0f ? glm::normalize(to_eye) : lighting.view_direction;
            LightingTerms<float> terms = evaluate_gltf(p, n, v, s, set);
            if (lighting.environment) terms.ambient = gltf_environment(*lighting.environment, n, v, s);
            c = terms.sum();
        } else {
            const glm::vec3 ambient =
                lighting.environment ? lighting.environment->irradiance_over_pi(n) : params.global_ambient;
            c = evaluate_lighting(p, n, m, set, params, DynamicLighting{params.specular, params.local_viewer}, ambient)
                    .sum();
        }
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
