// Compiled once per SIMD target (Highway's foreach_target.h), as shading_simd.cpp.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "core/render/surface_simd.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/contrib/math/math-inl.h>
#include <hwy/highway.h>

#include "core/render/lanes-inl.h"

#include "core/render/surface_simd.h"

#include <algorithm>
#include <cmath>
#include <limits>

HWY_BEFORE_NAMESPACE();
namespace shade {
namespace HWY_NAMESPACE {

/// A whole number held as a float, held within ±2³⁰ so that its conversion to int is
/// defined on every target (Highway's emulated one casts); wrapping needs no more.
HWY_INLINE V in_int_range(D d, V i) {
    const V big = hn::Set(d, 1073741824.0f);
    return hn::Min(hn::Max(i, hn::Neg(big)), big);
}

/// wrap_index of core/scene/texture.cpp in lanes, for whole numbers `i` held as floats,
/// each lane's level of size n (all powers of two when `power_of_two`). The result is
/// clamped into [0, n) whatever i is (a uv too large for exact arithmetic reads some
/// texel, never memory outside the level).
HWY_INLINE VI wrap_lanes(D d, V i, VI n, Wrap wrap, bool power_of_two) {
    const DI di;
    i = in_int_range(d, i);
    const VI one = hn::Set(di, 1);
    // A power of two: the low bits of the two's-complement index are i mod n.
    if (wrap == Wrap::repeat && power_of_two) return hn::And(hn::ConvertTo(di, i), hn::Sub(n, one));
    VI m;
    if (wrap == Wrap::clamp_to_edge) {
        m = hn::ConvertTo(di, i);
    } else {
        // i − period·⌊i / period⌋, exact while |i| < 2²³; a quotient rounded across a whole
        // number leaves k one period out, which the two steps bring back.
        const VI period = wrap == Wrap::repeat ? n : hn::Add(n, n);
        const V p = hn::ConvertTo(d, period);
        VI k = hn::ConvertTo(di, hn::NegMulAdd(hn::Floor(hn::Div(i, p)), p, i));
        k = hn::IfThenElse(hn::Lt(k, hn::Zero(di)), hn::Add(k, period), k);
        k = hn::IfThenElse(hn::Gt(k, hn::Sub(period, one)), hn::Sub(k, period), k);
        m = wrap == Wrap::repeat ? k : hn::IfThenElse(hn::Lt(k, n), k, hn::Sub(hn::Sub(period, one), k));
    }
    return hn::Min(hn::Max(m, hn::Zero(di)), hn::Sub(n, one));
}

/// Channel c of the lanes' texels from their gathered 32-bit words: level 0's RGBA8 word,
/// or a mip's word c / 2 (two 16-bit channels). Codes are returned as they are (`scaled`
/// false: the caller divides the filtered sum once) except level 0's sRGB colour, which
/// is its table's linear value (`scaled` true).
HWY_INLINE V channel(D d, const SimdLookup& lookup, const SimdTextureLevel& level, const VI (&words)[2], int c,
                     bool& scaled) {
    const DI di;
    scaled = false;
    if (level.mip)
        return hn::ConvertTo(d, hn::And(hn::ShiftRightSame(words[c / 2], 16 * (c % 2)), hn::Set(di, 0xffff)));
    const VI code = hn::And(hn::ShiftRightSame(words[0], 8 * c), hn::Set(di, 0xff));
    if (c == 3 || !lookup.srgb) return hn::ConvertTo(d, code);
    scaled = true;
    return hn::GatherIndex(d, lookup.colour_table, code);
}

/// The 32-bit words of the lanes' texels at `index` that the lookup's channels need. A
/// mip texel's two words come in one 64-bit element: half the elements to gather, which
/// is what a gather costs.
HWY_INLINE void gather_words(const SimdLookup& lookup, const SimdTextureLevel& level, VI index, VI (&words)[2]) {
    const DI di;
    if (!level.mip) {
        words[0] = hn::GatherIndex(di, reinterpret_cast<const std::int32_t*>(level.codes), index);
        return;
    }
    const auto* mip_words = reinterpret_cast<const std::int32_t*>(level.mip);
#if HWY_TARGET == HWY_SCALAR  // one lane: no halves
    (void)lookup;
    words[0] = hn::GatherIndex(di, mip_words, hn::ShiftLeft<1>(index));
    words[1] = hn::GatherIndex(di, mip_words + 1, hn::ShiftLeft<1>(index));
#else
    if ((lookup.channels & 0b1100u) == 0) {  // R and G alone: the first word
        words[0] = hn::GatherIndex(di, mip_words, hn::ShiftLeft<1>(index));
        return;
    }
    const hn::Repartition<std::int64_t, DI> d64;
    const hn::Half<DI> half;
    const auto* texels = reinterpret_cast<const std::int64_t*>(level.mip);
    const auto lower = hn::GatherIndex(d64, texels, hn::PromoteTo(d64, hn::LowerHalf(half, index)));
    const auto upper = hn::GatherIndex(d64, texels, hn::PromoteTo(d64, hn::UpperHalf(half, index)));
    // Little-endian: a texel's first word (R, G) is its element's low half.
    words[0] = hn::ConcatEven(di, hn::BitCast(di, upper), hn::BitCast(di, lower));
    words[1] = hn::ConcatOdd(di, hn::BitCast(di, upper), hn::BitCast(di, lower));
#endif
}

/// A level's four texels around each lane's (u, v) (wrapped, row-major indices: top
/// left, top right, bottom left, bottom right) and the bilinear weights between them.
struct Corners {
    VI index[4];
    V tx, ty;
};

/// The corners in lanes whose levels are w × h texels, rows `stride` apart, starting at
/// texel `offset` of their array (as filter_level: the two roundings of u·w − ½ kept apart).
HWY_INLINE Corners corners(D d, const SimdLookup& lookup, VI w, VI h, VI stride, VI offset, V u, V v) {
    const V fx = hn::Sub(hn::Mul(u, hn::ConvertTo(d, w)), hn::Set(d, 0.5f));
    const V fy = hn::Sub(hn::Mul(v, hn::ConvertTo(d, h)), hn::Set(d, 0.5f));
    const V x0 = hn::Floor(fx), y0 = hn::Floor(fy);
    const V one = hn::Set(d, 1.0f);
    const bool pow2 = lookup.power_of_two;
    const VI xa = wrap_lanes(d, x0, w, lookup.wrap_s, pow2),
             xb = wrap_lanes(d, hn::Add(x0, one), w, lookup.wrap_s, pow2);
    const VI ya = wrap_lanes(d, y0, h, lookup.wrap_t, pow2),
             yb = wrap_lanes(d, hn::Add(y0, one), h, lookup.wrap_t, pow2);
    const VI row_a = hn::Add(offset, hn::Mul(ya, stride)), row_b = hn::Add(offset, hn::Mul(yb, stride));
    return {{hn::Add(row_a, xa), hn::Add(row_a, xb), hn::Add(row_b, xa), hn::Add(row_b, xb)},
            hn::Sub(fx, x0),
            hn::Sub(fy, y0)};
}

/// Level 0's corners.
HWY_INLINE Corners level0_corners(D d, const SimdLookup& lookup, V u, V v) {
    const DI di;
    return corners(d, lookup, hn::Set(di, lookup.level_width[0]), hn::Set(di, lookup.level_height[0]),
                   hn::Set(di, lookup.level_stride[0]), hn::Zero(di), u, v);
}

/// The corners of each lane at its own mip level (≥ 1), as texel indices into the chain.
HWY_INLINE Corners chain_corners(D d, const SimdLookup& lookup, VI level, V u, V v) {
    const DI di;
    return corners(d, lookup, hn::GatherIndex(di, lookup.level_width.data(), level),
                   hn::GatherIndex(di, lookup.level_height.data(), level),
                   hn::GatherIndex(di, lookup.level_stride.data(), level),
                   hn::GatherIndex(di, lookup.level_offset.data(), level), u, v);
}

/// Adds weight · the bilinear lookup of one level at the corners to out (the channels read).
HWY_INLINE void add_bilinear(D d, const SimdLookup& lookup, const SimdTextureLevel& level, const Corners& at, V weight,
                             V (&out)[4]) {
    const DI di;
    const V one = hn::Set(d, 1.0f);
    VI w00[2] = {hn::Zero(di), hn::Zero(di)}, w01[2] = {w00[0], w00[1]}, w10[2] = {w00[0], w00[1]},
       w11[2] = {w00[0], w00[1]};
    gather_words(lookup, level, at.index[0], w00), gather_words(lookup, level, at.index[1], w01);
    gather_words(lookup, level, at.index[2], w10), gather_words(lookup, level, at.index[3], w11);
    const V tx = at.tx, ty = at.ty;
    const V sx = hn::Sub(one, tx), sy = hn::Sub(one, ty);
    const V per_code = hn::Set(d, level.mip ? 1.0f / 65535.0f : 1.0f / 255.0f);
    for (int c = 0; c < 4; ++c) {
        if (!(lookup.channels >> c & 1u)) continue;
        // glm::mix(a, b, t) = a·(1 − t) + b·t, as the scalar filter, on the codes, then
        // scaled once by the inverse of the largest code (the scalar code divides each
        // texel: a few ulps apart).
        bool scaled;
        const V a = channel(d, lookup, level, w00, c, scaled), b = channel(d, lookup, level, w01, c, scaled);
        const V e = channel(d, lookup, level, w10, c, scaled), f = channel(d, lookup, level, w11, c, scaled);
        const V top = hn::MulAdd(b, tx, hn::Mul(a, sx)), bottom = hn::MulAdd(f, tx, hn::Mul(e, sx));
        V value = hn::MulAdd(bottom, ty, hn::Mul(top, sy));
        if (!scaled) value = hn::Mul(value, per_code);
        out[c] = hn::MulAdd(weight, value, out[c]);
    }
}

/// The level of detail's two levels at each lane, as Texture::sample picks them: lo, and
/// lo + 1 with weight t (t = 0: magnified, no mips, or the last level).
struct Levels {
    VI lo;
    V t;
};

HWY_INLINE Levels levels_of(D d, const SimdLookup& lookup, V dudx, V dvdx, V dudy, V dvdy) {
    const DI di;
    Levels out{hn::Zero(di), hn::Zero(d)};
    const int top = int(lookup.level_width.size()) - 1;
    if (!lookup.mipmaps || top == 0) return out;
    const V infinity = hn::Set(d, std::numeric_limits<float>::infinity());
    const V w0 = hn::Set(d, float(lookup.level_width[0])), h0 = hn::Set(d, float(lookup.level_height[0]));
    const V ax = hn::Mul(dudx, w0), bx = hn::Mul(dvdx, h0), ay = hn::Mul(dudy, w0), by = hn::Mul(dvdy, h0);
    const V rho = hn::Max(hn::Sqrt(hn::MulAdd(ax, ax, hn::Mul(bx, bx))), hn::Sqrt(hn::MulAdd(ay, ay, hn::Mul(by, by))));
    const auto usable = hn::And(hn::Gt(rho, hn::Zero(d)), hn::Lt(rho, infinity));
    const V lod = hn::IfThenElseZero(usable, hn::Log2(d, hn::IfThenElse(usable, rho, hn::Set(d, 1.0f))));
    const auto minified = hn::Gt(lod, hn::Zero(d));
    const V clamped = hn::Min(lod, hn::Set(d, float(top)));
    const V lo = hn::IfThenElseZero(minified, hn::Floor(clamped));
    out.t = hn::IfThenElseZero(minified, hn::Sub(clamped, lo));
    out.lo = hn::ConvertTo(di, lo);
    return out;
}

/// A non-finite uv reads at 0, as Texture::sample.
HWY_INLINE void finite_uv(D d, V& u, V& v) {
    const V infinity = hn::Set(d, std::numeric_limits<float>::infinity());
    const auto finite = hn::And(hn::Lt(hn::Abs(u), infinity), hn::Lt(hn::Abs(v), infinity));
    u = hn::IfThenElseZero(finite, u), v = hn::IfThenElseZero(finite, v);
}

/// Lanes that do not read a pass (weight 0) take a reading lane's texels: their own
/// corners there would be lines no lookup needs.
HWY_INLINE void keep_to_reading_lanes(D d, V weight, Corners& at) {
    const DI di;
    const auto reads = hn::RebindMask(di, hn::Gt(weight, hn::Zero(d)));
    if (hn::AllTrue(di, reads)) return;
    const intptr_t lane = hn::FindFirstTrue(di, reads);
    if (lane < 0) return;
    alignas(64) std::int32_t index[simd_max_lanes];
    for (VI& corner : at.index) {
        hn::Store(corner, di, index);
        corner = hn::IfThenElse(reads, corner, hn::Set(di, index[lane]));
    }
}

/// Asks for the lines the samples four rows below will read first (their bottom texel
/// row, which no sample above them reads), guessed on these samples' planes, for every
/// texture of a footprint and every other lane (neighbours mostly share a line). A
/// minified lookup of a large map finds its lines in no cache, and asked for a few rows
/// early they arrive in time (docs/performance.md).
HWY_INLINE void prefetch(D d, const Corners& below, const std::uint8_t* const* bases, std::size_t count,
                         std::size_t texel_bytes) {
    const DI di;
    alignas(64) std::int32_t bottom[simd_max_lanes];
    hn::Store(below.index[2], di, bottom);
    for (std::size_t m = 0; m < count; ++m) {
        if (!bases[m]) continue;
        for (std::size_t lane = 0; lane < hn::Lanes(d); lane += 2)
            __builtin_prefetch(bases[m] + std::size_t(bottom[lane]) * texel_bytes);
    }
}

/// The corners' indices in a chain whose texels are `pitch` apart.
HWY_INLINE Corners scaled(const Corners& at, std::int32_t pitch) {
    if (pitch == 1) return at;
    const DI di;
    Corners out = at;
    for (VI& index : out.index) index = hn::Mul(index, hn::Set(di, pitch));
    return out;
}

/// Texture::sample in lanes for lookups that share a footprint (`members` of `lookups`):
/// level 0 where lanes read it, then each lane's lower mip level and its upper one (two
/// passes however many levels the lanes span), the corners found once a pass for every
/// texture, each filtered bilinear and weighted.
HWY_INLINE void sample_lanes(D d, const SimdLookup* lookups, const int* members, std::size_t count, V u, V v, V dudx,
                             V dvdx, V dudy, V dvdy, V (*out)[4]) {
    const DI di;
    finite_uv(d, u, v);
    for (std::size_t m = 0; m < count; ++m)
        for (V& o : out[members[m]]) o = hn::Zero(d);
    const SimdLookup& first = lookups[members[0]];
    const Levels levels = levels_of(d, first, dudx, dvdx, dudy, dvdy);
    const V one = hn::Set(d, 1.0f), rows = hn::Set(d, 4.0f);
    V u_below = hn::MulAdd(rows, dudy, u), v_below = hn::MulAdd(rows, dvdy, v);
    finite_uv(d, u_below, v_below);  // a non-finite derivative guesses nothing
    const std::uint8_t* bases[surface_slot_count];
    const auto lo_is = [&](int level) { return hn::RebindMask(d, hn::Eq(levels.lo, hn::Set(di, level))); };
    const V level0 = hn::IfThenElseZero(lo_is(0), hn::Sub(one, levels.t));
    if (!hn::AllTrue(d, hn::Eq(level0, hn::Zero(d)))) {
        Corners at = level0_corners(d, first, u, v);
        keep_to_reading_lanes(d, level0, at);
        for (std::size_t m = 0; m < count; ++m) bases[m] = lookups[members[m]].level0.codes;
        prefetch(d, level0_corners(d, first, u_below, v_below), bases, count, 4);
        for (std::size_t m = 0; m < count; ++m) {
            const SimdLookup& lookup = lookups[members[m]];
            add_bilinear(d, lookup, lookup.level0, at, level0, out[members[m]]);
        }
    }
    if (!first.chain.mip) return;
    // An interleaved chain's texels are asked for once, at its first and last maps'
    // (a texel of all of them spans at most those two lines).
    std::int32_t pitch = 1;
    for (std::size_t m = 0; m < count; ++m) {
        const SimdLookup& lookup = lookups[members[m]];
        const bool ends = lookup.chain_slot == 0 || lookup.chain_slot == lookup.chain_pitch - 1;
        bases[m] = ends ? reinterpret_cast<const std::uint8_t*>(lookup.chain.mip) : nullptr;
        pitch = m == 0 ? lookup.chain_pitch : (pitch == lookup.chain_pitch ? pitch : 0);
    }
    // The lower mip level: lo (weight 1 − t), or level 1 where lo is 0 (weight t); the
    // upper: lo + 1 where lo ≥ 1 and t > 0 (weight t), else the lower again, unweighted.
    const auto at_zero = lo_is(0);
    const VI lower_level = hn::Max(levels.lo, hn::Set(di, 1));
    const V lower = hn::IfThenElse(at_zero, levels.t, hn::Sub(one, levels.t));
    const auto has_upper = hn::AndNot(at_zero, hn::Gt(levels.t, hn::Zero(d)));
    const V upper = hn::IfThenElseZero(has_upper, levels.t);
    const VI upper_level =
        hn::IfThenElse(hn::RebindMask(di, has_upper), hn::Add(levels.lo, hn::Set(di, 1)), lower_level);
    for (int pass = 0; pass < 2; ++pass) {
        const V weight = pass == 0 ? lower : upper;
        if (hn::AllTrue(d, hn::Eq(weight, hn::Zero(d)))) continue;
        const VI level = pass == 0 ? lower_level : upper_level;
        Corners at = chain_corners(d, first, level, u, v);
        keep_to_reading_lanes(d, weight, at);
        if (pitch > 0) {  // the footprint's maps in one chain (or none interleaved): scaled once
            prefetch(d, scaled(chain_corners(d, first, level, u_below, v_below), pitch), bases, count, 8);
            const Corners in_chain = scaled(at, pitch);
            for (std::size_t m = 0; m < count; ++m) {
                const SimdLookup& lookup = lookups[members[m]];
                add_bilinear(d, lookup, lookup.chain, in_chain, weight, out[members[m]]);
            }
            continue;
        }
        for (std::size_t m = 0; m < count; ++m) {  // maps of chains of other pitches
            const SimdLookup& lookup = lookups[members[m]];
            add_bilinear(d, lookup, lookup.chain, scaled(at, lookup.chain_pitch), weight, out[members[m]]);
        }
    }
}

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
    if (t.levels.size() > 1) {
        l.chain.mip = t.mip_store->data() + std::size_t(t.mip_slot) * 4;
        l.chain_pitch = t.mip_pitch, l.chain_slot = t.mip_slot;
    }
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
