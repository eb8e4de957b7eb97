// Compiled once per SIMD target (Highway's foreach_target.h), as shading_simd.cpp.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "core/render/surface_simd.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/contrib/math/math-inl.h>
#include <hwy/highway.h>

#include "core/render/lanes-inl.h"
#include "core/render/texture_lanes-inl.h"

#include "core/render/surface_simd.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

HWY_BEFORE_NAMESPACE();
namespace shade {
namespace HWY_NAMESPACE {

void SampleLookup(const SimdLookup& lookup, const float* u, const float* v, const float* dudx, const float* dvdx,
                  const float* dudy, const float* dvdy, std::size_t count, float* const out[4]) {
    const D d;
    for (std::size_t i = 0; i < count; i += hn::Lanes(d)) {
        V texel[1][4];
        const int only = 0;
        sample_lanes(d, &lookup, &only, 1, hn::LoadU(d, u + i), hn::LoadU(d, v + i), hn::LoadU(d, dudx + i),
                     hn::LoadU(d, dvdx + i), hn::LoadU(d, dudy + i), hn::LoadU(d, dvdy + i), texel);
        for (int c = 0; c < 4; ++c) hn::StoreU(texel[0][c], d, out[c] + i);
    }
}

/// A point's material in lanes: the fields either lighting model reads.
struct MaterialLanes {
    V ambient[3], diffuse[3], specular[3], emission[3], shininess;
    V base[3], f0[3], metallic, roughness, specular_weight, occlusion;
};

HWY_INLINE MaterialLanes constant_material(D d, const ClassicMaterial& m, const PbrSurface<float>& pbr) {
    MaterialLanes out;
    for (int c = 0; c < 3; ++c) {
        out.ambient[c] = hn::Set(d, m.ambient[c]), out.diffuse[c] = hn::Set(d, m.diffuse[c]);
        out.specular[c] = hn::Set(d, m.specular[c]), out.emission[c] = hn::Set(d, m.emission[c]);
        out.base[c] = hn::Set(d, pbr.base[c]), out.f0[c] = hn::Set(d, pbr.f0[c]);
    }
    out.shininess = hn::Set(d, m.shininess);
    out.metallic = hn::Set(d, pbr.metallic), out.roughness = hn::Set(d, pbr.roughness);
    out.specular_weight = hn::Set(d, pbr.specular_weight), out.occlusion = hn::Set(d, pbr.occlusion);
    return out;
}

HWY_INLINE V clamp01(D d, V x) { return hn::Min(hn::Max(x, hn::Zero(d)), hn::Set(d, 1.0f)); }

/// shininess_from_roughness for a roughness in [0, 1]: 2/α² − 2 within [0, 10000] (α² = 0
/// divides to +∞, which the clamp takes to the mirror's end, as the scalar test does).
HWY_INLINE V shininess_of(D d, V roughness) {
    const V alpha = hn::Mul(roughness, roughness);
    const V s = hn::Sub(hn::Div(hn::Set(d, 2.0f), hn::Mul(alpha, alpha)), hn::Set(d, 2.0f));
    return hn::Min(hn::Max(s, hn::Zero(d)), hn::Set(d, max_mapped_shininess));
}

/// classic_from_gltf and pbr_surface, metallic-roughness, at the lanes' texels (white
/// where a slot is empty).
HWY_INLINE MaterialLanes mapped_material(D d, const SimdSurfaceDraw& draw, const V (&base)[3], V mr_g, V mr_b,
                                         V occlusion_r, const V (&emissive)[3]) {
    const GltfMaterialInputs& in = draw.inputs;
    MaterialLanes out;
    const V one = hn::Set(d, 1.0f);
    const V metallic = clamp01(d, hn::Mul(hn::Set(d, in.metallic), mr_b));
    const V roughness = clamp01(d, hn::Mul(hn::Set(d, in.roughness), mr_g));
    const V alpha = hn::Mul(roughness, roughness), rest = hn::Sub(one, alpha);
    const V occlusion = hn::MulAdd(hn::Set(d, in.occlusion_strength), hn::Sub(occlusion_r, one), one);
    const V keep = hn::Sub(one, metallic);
    for (int c = 0; c < 3; ++c) {
        const V rgb = hn::Mul(hn::Set(d, in.base_color[c]), base[c]);
        out.base[c] = rgb;
        out.f0[c] = hn::Set(d, 0.04f * in.specular_color[c]);
        out.emission[c] = hn::Mul(hn::Set(d, in.emissive[c]), emissive[c]);
        // glm::mix(f0, rgb, metallic) = f0·(1 − metallic) + rgb·metallic
        out.specular[c] = hn::Mul(hn::MulAdd(rgb, metallic, hn::Mul(hn::Set(d, draw.f0_classic[c]), keep)), rest);
        out.diffuse[c] = hn::Mul(rgb, hn::NegMulAdd(metallic, rest, one));
        out.ambient[c] = hn::Mul(hn::MulAdd(metallic, out.specular[c], out.diffuse[c]), occlusion);
    }
    out.shininess = shininess_of(d, roughness);
    out.metallic = metallic, out.roughness = roughness;
    out.specular_weight = hn::Set(d, in.specular_weight), out.occlusion = occlusion;
    return out;
}

HWY_INLINE Vec3V cross(const Vec3V& a, const Vec3V& b) {
    return {hn::MulSub(a.y, b.z, hn::Mul(a.z, b.y)), hn::MulSub(a.z, b.x, hn::Mul(a.x, b.z)),
            hn::MulSub(a.x, b.y, hn::Mul(a.y, b.x))};
}

/// perturb_normal of core/render/surface_maps.h: n (unit) where the tangent degenerates.
HWY_INLINE Vec3V perturb(D d, const Vec3V& n, const V (&tangent)[4], const V (&texel)[4], float scale) {
    const V infinity = hn::Set(d, std::numeric_limits<float>::infinity());
    const Vec3V raw{tangent[0], tangent[1], tangent[2]};
    const V along = dot(n, raw);
    const Vec3V t0{hn::NegMulAdd(n.x, along, raw.x), hn::NegMulAdd(n.y, along, raw.y),
                   hn::NegMulAdd(n.z, along, raw.z)};
    V len_t;
    const Vec3V t = normalize_or(d, t0, n, &len_t);
    const auto usable = hn::And(hn::Gt(len_t, hn::Set(d, 1e-12f)), hn::Lt(len_t, infinity));
    const V sign = hn::IfThenElse(hn::Lt(tangent[3], hn::Zero(d)), hn::Set(d, -1.0f), hn::Set(d, 1.0f));
    const Vec3V c = cross(n, t);
    const Vec3V b{hn::Mul(sign, c.x), hn::Mul(sign, c.y), hn::Mul(sign, c.z)};
    const V one = hn::Set(d, 1.0f), two = hn::Set(d, 2.0f);
    const V lx = hn::Mul(hn::MulSub(two, texel[0], one), hn::Set(d, scale));
    const V ly = hn::Mul(hn::MulSub(two, texel[1], one), hn::Set(d, scale));
    const V lz = hn::MulSub(two, texel[2], one);
    const Vec3V p{hn::MulAdd(lx, t.x, hn::MulAdd(ly, b.x, hn::Mul(lz, n.x))),
                  hn::MulAdd(lx, t.y, hn::MulAdd(ly, b.y, hn::Mul(lz, n.y))),
                  hn::MulAdd(lx, t.z, hn::MulAdd(ly, b.z, hn::Mul(lz, n.z)))};
    V len;
    const Vec3V unit = normalize_or(d, p, n, &len);
    const auto ok = hn::And(usable, hn::Lt(len, infinity));
    return {hn::IfThenElse(ok, unit.x, n.x), hn::IfThenElse(ok, unit.y, n.y), hn::IfThenElse(ok, unit.z, n.z)};
}

/// The lanes' surface: position, unit normal, uv sets with their derivatives, tangent.
struct SurfaceLanes {
    Vec3V p, n;
    V uv[2][2], dx[2][2], dy[2][2];
    V tangent[4];
};

/// One draw's material at every lane (its maps sampled; the lanes of other draws are
/// computed too and dropped by the caller), and its normal.
HWY_INLINE MaterialLanes draw_material(D d, const SimdSurfaceDraw& draw, const SurfaceLanes& s, Vec3V& n) {
    n = s.n;
    if (draw.kind == SurfaceKind::constant) return constant_material(d, draw.classic, draw.pbr);
    V looked[surface_slot_count][4];
    for (const std::vector<int>& members : draw.footprints) {
        const SimdLookup& lookup = draw.lookups[std::size_t(members[0])];
        const int set = lookup.texcoord;
        V u = s.uv[set][0], v = s.uv[set][1];
        V dux = s.dx[set][0], dvx = s.dx[set][1], duy = s.dy[set][0], dvy = s.dy[set][1];
        if (lookup.transformed) {  // uv' = M·(u, v, 1); the derivatives through M's linear part
            const glm::mat3& m = lookup.transform;
            const auto apply = [&](V x, V y, bool affine, V& ox, V& oy) {
                ox = hn::MulAdd(hn::Set(d, m[0][0]), x,
                                hn::MulAdd(hn::Set(d, m[1][0]), y, hn::Set(d, affine ? m[2][0] : 0.0f)));
                oy = hn::MulAdd(hn::Set(d, m[0][1]), x,
                                hn::MulAdd(hn::Set(d, m[1][1]), y, hn::Set(d, affine ? m[2][1] : 0.0f)));
            };
            apply(V(u), V(v), true, u, v);
            apply(V(dux), V(dvx), false, dux, dvx);
            apply(V(duy), V(dvy), false, duy, dvy);
        }
        sample_lanes(d, draw.lookups.data(), members.data(), members.size(), u, v, dux, dvx, duy, dvy, looked);
    }
    const V one = hn::Set(d, 1.0f);
    const auto texel = [&](int slot, int c) {
        const int j = draw.lookup_of_slot[slot];
        return j < 0 ? one : looked[j][c];
    };
    const V base[3] = {texel(surface_base, 0), texel(surface_base, 1), texel(surface_base, 2)};
    if (draw.kind == SurfaceKind::base_texture) {  // GL's colour material; glTF's base
        MaterialLanes out = constant_material(d, draw.classic, draw.pbr);
        for (int c = 0; c < 3; ++c) {
            out.ambient[c] = hn::Mul(out.ambient[c], base[c]);
            out.diffuse[c] = hn::Mul(out.diffuse[c], base[c]);
            out.base[c] = hn::Mul(out.base[c], base[c]);
        }
        return out;
    }
    if (draw.normal_mapped) {
        const int j = draw.lookup_of_slot[surface_normal];
        n = perturb(d, s.n, s.tangent, looked[j], draw.inputs.normal_scale);
    }
    const V emissive[3] = {texel(surface_emissive, 0), texel(surface_emissive, 1), texel(surface_emissive, 2)};
    return mapped_material(d, draw, base, texel(surface_metallic_roughness, 1), texel(surface_metallic_roughness, 2),
                           texel(surface_occlusion, 0), emissive);
}

HWY_INLINE void blend_into(hn::Mask<D> mine, bool first, const MaterialLanes& from, MaterialLanes& to) {
    const auto pick = [&](V& dst, V src) { dst = first ? src : hn::IfThenElse(mine, src, dst); };
    for (int c = 0; c < 3; ++c) {
        pick(to.ambient[c], from.ambient[c]), pick(to.diffuse[c], from.diffuse[c]);
        pick(to.specular[c], from.specular[c]), pick(to.emission[c], from.emission[c]);
        pick(to.base[c], from.base[c]), pick(to.f0[c], from.f0[c]);
    }
    pick(to.shininess, from.shininess), pick(to.metallic, from.metallic), pick(to.roughness, from.roughness);
    pick(to.specular_weight, from.specular_weight), pick(to.occlusion, from.occlusion);
}

HWY_INLINE void store_material(D d, const MaterialLanes& m, Brdf brdf, SimdMaterials& out, std::size_t i) {
    for (int c = 0; c < 3; ++c) hn::StoreU(m.emission[c], d, out.emission[c].data() + i);
    if (brdf == Brdf::gltf) {
        for (int c = 0; c < 3; ++c) {
            hn::StoreU(m.base[c], d, out.base[c].data() + i);
            hn::StoreU(m.f0[c], d, out.f0[c].data() + i);
        }
        hn::StoreU(m.metallic, d, out.metallic.data() + i), hn::StoreU(m.roughness, d, out.roughness.data() + i);
        hn::StoreU(m.specular_weight, d, out.specular_weight.data() + i);
        hn::StoreU(m.occlusion, d, out.occlusion.data() + i);
        return;
    }
    for (int c = 0; c < 3; ++c) {
        hn::StoreU(m.ambient[c], d, out.ambient[c].data() + i);
        hn::StoreU(m.diffuse[c], d, out.diffuse[c].data() + i);
        hn::StoreU(m.specular[c], d, out.specular[c].data() + i);
    }
    hn::StoreU(m.shininess, d, out.shininess.data() + i);
}

void SurfacePoints(const SimdSamples& samples, const SimdTriangles& triangles, const SimdSurfaceTriangles& surface,
                   const std::vector<SimdSurfaceDraw>& draws, SurfaceNeeds needs, Brdf brdf, SimdPoints& points,
                   SimdMaterials& materials) {
    const D d;
    const DI di;
    alignas(64) std::int32_t ids[simd_max_lanes];
    const int sets = needs.second_uv ? 2 : 1;
    for (std::size_t i = 0; i < samples.count; i += hn::Lanes(d)) {
        const VI t = hn::LoadU(di, &samples.triangle[i]);
        V a[3], b[3], c[3], world[3][3], normal[3][3], flip;
        V uv[2][3][2], tangent[3][4];  // zero where the frame reads none
        for (auto& set : uv)
            for (auto& vertex : set) vertex[0] = vertex[1] = hn::Zero(d);
        for (auto& vertex : tangent)
            for (V& field : vertex) field = hn::Zero(d);
        fetch_triangle_fields(d, t, ids, [&](const auto& take) {
            for (int k = 0; k < 3; ++k) {
                take(a[k], triangles.a[k]), take(b[k], triangles.b[k]), take(c[k], triangles.c[k]);
                for (int j = 0; j < 3; ++j)
                    take(world[k][j], triangles.world[k][j]), take(normal[k][j], triangles.normal[k][j]);
                for (int set = 0; set < sets; ++set)
                    take(uv[set][k][0], surface.uv[set][k][0]), take(uv[set][k][1], surface.uv[set][k][1]);
                if (needs.tangents)
                    for (int j = 0; j < 4; ++j) take(tangent[k][j], surface.tangent[k][j]);
            }
            take(flip, surface.flip);
        });
        const V x = hn::LoadU(d, &samples.x[i]), y = hn::LoadU(d, &samples.y[i]);
        // The weights here, one pixel right and one down (a uv's derivatives, as uv_at).
        V q[3], right[3], down[3];
        for (int k = 0; k < 3; ++k) {
            q[k] = hn::MulAdd(a[k], x, hn::MulAdd(b[k], y, c[k]));
            right[k] = hn::Add(q[k], a[k]), down[k] = hn::Add(q[k], b[k]);
        }
        const auto normalise = [&](V(&w)[3]) {
            const V inv = hn::Div(hn::Set(d, 1.0f), hn::Add(w[0], hn::Add(w[1], w[2])));
            for (V& wk : w) wk = hn::Mul(wk, inv);
        };
        normalise(q), normalise(right), normalise(down);
        const auto at = [&](const V(&w)[3], const auto& field) {
            return hn::MulAdd(w[2], field(2), hn::MulAdd(w[1], field(1), hn::Mul(w[0], field(0))));
        };
        SurfaceLanes s;
        for (V& field : s.tangent) field = hn::Zero(d);
        for (int j = 0; j < 2; ++j) s.uv[1][j] = s.dx[1][j] = s.dy[1][j] = hn::Zero(d);
        s.p = {at(q, [&](int k) { return world[k][0]; }), at(q, [&](int k) { return world[k][1]; }),
               at(q, [&](int k) { return world[k][2]; })};
        const Vec3V zero{hn::Zero(d), hn::Zero(d), hn::Zero(d)};
        s.n = normalize_or(d,
                           Vec3V{at(q, [&](int k) { return normal[k][0]; }), at(q, [&](int k) { return normal[k][1]; }),
                                 at(q, [&](int k) { return normal[k][2]; })},
                           zero);
        for (int set = 0; set < sets; ++set) {
            for (int j = 0; j < 2; ++j) {
                const auto field = [&](int k) { return uv[set][k][j]; };
                s.uv[set][j] = at(q, field);
                s.dx[set][j] = hn::Sub(at(right, field), s.uv[set][j]);
                s.dy[set][j] = hn::Sub(at(down, field), s.uv[set][j]);
            }
        }
        if (needs.tangents)
            for (int j = 0; j < 4; ++j) s.tangent[j] = at(q, [&](int k) { return tangent[k][j]; });
        // The lanes' draws, one at a time (a tile's samples mostly see one).
        const VI draw_of = hn::GatherIndex(di, surface.draw.data(), t);
        hn::Store(draw_of, di, ids);
        MaterialLanes material;
        Vec3V n = s.n;
        auto remaining = hn::FirstN(d, hn::Lanes(d));
        for (intptr_t lane; (lane = hn::FindFirstTrue(d, remaining)) >= 0;) {
            const auto mine = hn::RebindMask(d, hn::Eq(draw_of, hn::Set(di, ids[lane])));
            Vec3V drawn;
            const MaterialLanes m = draw_material(d, draws[std::size_t(ids[lane])], s, drawn);
            const bool first = lane == 0;
            blend_into(mine, first, m, material);
            n = {first ? drawn.x : hn::IfThenElse(mine, drawn.x, n.x),
                 first ? drawn.y : hn::IfThenElse(mine, drawn.y, n.y),
                 first ? drawn.z : hn::IfThenElse(mine, drawn.z, n.z)};
            remaining = hn::AndNot(mine, remaining);
        }
        hn::StoreU(s.p.x, d, points.px.data() + i), hn::StoreU(s.p.y, d, points.py.data() + i);
        hn::StoreU(s.p.z, d, points.pz.data() + i);
        hn::StoreU(hn::Mul(n.x, flip), d, points.nx.data() + i),
            hn::StoreU(hn::Mul(n.y, flip), d, points.ny.data() + i);
        hn::StoreU(hn::Mul(n.z, flip), d, points.nz.data() + i);
        store_material(d, material, brdf, materials, i);
    }
}

}  // namespace HWY_NAMESPACE
}  // namespace shade
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace shade {

HWY_EXPORT(SampleLookup);
HWY_EXPORT(SurfacePoints);

bool lanes_sample(const Texture& t) {
    const Sampler& s = t.sampler;
    return t.codes && t.codes->bits == 8 && s.mag == Filter::linear && s.min == Filter::linear &&
           (!s.mipmaps || s.mip == Filter::linear);
}

SimdLookup lookup_of(const Texture& t, int texcoord, const TextureSlot* slot, unsigned channels) {
    SimdLookup l;
    l.level0.codes = t.codes->data.data();
    if (t.levels.size() > 1) l.chain.mip = t.mip_store->data();
    l.texel_pitch = t.texel_pitch;
    for (int c = 0; c < 4; ++c) l.channel_code[c] = t.channel_code[std::size_t(c)];
    for (const MipLevel& m : t.levels) {
        l.level_width.push_back(m.width), l.level_height.push_back(m.height), l.level_stride.push_back(m.stride);
        l.level_offset.push_back(std::int32_t(m.offset));
    }
    const int w = t.levels[0].width, h = t.levels[0].height;
    l.power_of_two = (w & (w - 1)) == 0 && (h & (h - 1)) == 0;
    l.srgb = t.srgb();
    l.colour_table = t.code_table8();
    l.wrap_s = t.sampler.wrap_s, l.wrap_t = t.sampler.wrap_t;
    l.mipmaps = t.sampler.mipmaps;
    l.texcoord = texcoord;
    if (slot && slot->transformed) l.transformed = true, l.transform = slot->uv_transform;
    l.channels = channels;
    return l;
}

void group_footprints(SimdSurfaceDraw& draw) {
    draw.footprints.clear();
    const auto same = [](const SimdLookup& a, const SimdLookup& b) {
        return a.texcoord == b.texcoord && a.transformed == b.transformed &&
               (!a.transformed || a.transform == b.transform) && a.wrap_s == b.wrap_s && a.wrap_t == b.wrap_t &&
               a.mipmaps == b.mipmaps && a.level_width == b.level_width && a.level_height == b.level_height;
    };
    for (std::size_t j = 0; j < draw.lookups.size(); ++j) {
        bool placed = false;
        for (std::vector<int>& group : draw.footprints) {
            if (same(draw.lookups[std::size_t(group[0])], draw.lookups[j])) {
                group.push_back(int(j));
                placed = true;
                break;
            }
        }
        if (!placed) draw.footprints.push_back({int(j)});
    }
    // A footprint's lookups of one array (a MipGroup's) side by side: sample_lanes
    // gathers each corner's words once for them.
    for (std::vector<int>& group : draw.footprints) {
        std::stable_sort(group.begin(), group.end(), [&](int a, int b) {
            const SimdLookup &x = draw.lookups[std::size_t(a)], &y = draw.lookups[std::size_t(b)];
            if (x.chain.mip != y.chain.mip) return std::less<const std::uint16_t*>()(x.chain.mip, y.chain.mip);
            return std::less<const std::uint8_t*>()(x.level0.codes, y.level0.codes);
        });
    }
}

std::int32_t SimdSurfaceTriangles::push(const glm::vec2 (&uvs)[2][3], const glm::vec4 (&tangents)[3], bool back,
                                        std::int32_t d) {
    if (count + lane_table_padding >= draw.size()) {  // as SimdTriangles grows
        const std::size_t grown = grown_rows(count);
        for (auto& set : uv)
            for (auto& vertex : set)
                for (auto& field : vertex) field.resize(grown);
        for (auto& vertex : tangent)
            for (auto& field : vertex) field.resize(grown);
        flip.resize(grown), draw.resize(grown);
    }
    const std::size_t i = count++;
    for (int set = 0; set < 2; ++set)
        for (int k = 0; k < 3; ++k) uv[set][k][0][i] = uvs[set][k].x, uv[set][k][1][i] = uvs[set][k].y;
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 4; ++j) tangent[k][j][i] = tangents[k][j];
    flip[i] = back ? -1.0f : 1.0f;
    draw[i] = d;
    return std::int32_t(i);
}

void surface_points(const SimdSamples& samples, const SimdTriangles& triangles, const SimdSurfaceTriangles& surface,
                    const std::vector<SimdSurfaceDraw>& draws, SurfaceNeeds needs, Brdf brdf, SimdPoints& points,
                    SimdMaterials& materials) {
    const std::size_t padded = (samples.count + simd_max_lanes - 1) / simd_max_lanes * simd_max_lanes;
    for (auto* field : {&points.px, &points.py, &points.pz, &points.nx, &points.ny, &points.nz}) field->resize(padded);
    points.material.resize(padded);  // loaded by shade_points, not read under per_point
    points.count = samples.count;
    materials.per_point = true;
    const bool gltf = brdf == Brdf::gltf;  // only the fields the model reads
    for (int c = 0; c < 3; ++c) {
        materials.emission[c].resize(padded);
        for (auto* field : {&materials.base[c], &materials.f0[c]}) field->resize(gltf ? padded : 0);
        for (auto* field : {&materials.ambient[c], &materials.diffuse[c], &materials.specular[c]})
            field->resize(gltf ? 0 : padded);
    }
    for (auto* field : {&materials.metallic, &materials.roughness, &materials.specular_weight, &materials.occlusion})
        field->resize(gltf ? padded : 0);
    materials.shininess.resize(gltf ? 0 : padded);
    HWY_DYNAMIC_DISPATCH(SurfacePoints)(samples, triangles, surface, draws, needs, brdf, points, materials);
}

void sample_lookup(const SimdLookup& lookup, const float* u, const float* v, const float* dudx, const float* dvdx,
                   const float* dudy, const float* dvdy, std::size_t count, float* const out[4]) {
    HWY_DYNAMIC_DISPATCH(SampleLookup)(lookup, u, v, dudx, dvdx, dudy, dvdy, count, out);
}

}  // namespace shade
#endif  // HWY_ONCE
