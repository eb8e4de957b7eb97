// Texture::sample in SIMD lanes, for the surface of core/render/surface_simd.cpp: each
// lane's wrapped texel corners, its levels of detail, level 0's RGBA8 codes (colours
// through their sRGB table) and the 16-bit mip arrays a material's maps share
// (MipGroup), filtered bilinear on one or two levels as the scalar lookup does.
// Included once per SIMD target after foreach_target.h, as lanes-inl.h.
#if defined(SHADE_RENDER_TEXTURE_LANES_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SHADE_RENDER_TEXTURE_LANES_INL_H_
#undef SHADE_RENDER_TEXTURE_LANES_INL_H_
#else
#define SHADE_RENDER_TEXTURE_LANES_INL_H_
#endif

#include <cstddef>
#include <cstdint>
#include <limits>

#include <hwy/contrib/math/math-inl.h>
#include <hwy/highway.h>

#include "core/render/lanes-inl.h"
#include "core/render/surface_simd.h"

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

/// The most 32-bit words a texel holds (a group's five maps' RGBA, MipGroup): at level 0
/// (8-bit codes) and in the mips (16-bit).
constexpr int max_code_words = 5, max_chain_words = 10;

/// The 32-bit words of a texel, `codes_per_word` codes each (4 at level 0, 2 in the mips),
/// that a lookup's channels are in (bit k: word k).
inline unsigned texel_words(const SimdLookup& lookup, int codes_per_word) {
    unsigned words = 0;
    for (int c = 0; c < 4; ++c) {
        const int code = lookup.channel_code[c];
        if (lookup.channels >> c & 1u && code >= 0) words |= 1u << (code / codes_per_word);
    }
    return words;
}

/// The 32-bit words `needed` (bit k: word k) of the lanes' level-0 texels at `index`,
/// `pitch` bytes a texel.
HWY_INLINE void gather_code_words(const std::uint8_t* codes, std::int32_t pitch, unsigned needed, VI index,
                                  VI (&words)[max_code_words]) {
    const DI di;
    const auto* code_words = reinterpret_cast<const std::int32_t*>(codes);
    const VI first = pitch == 4 ? index : hn::Mul(index, hn::Set(di, pitch / 4));
    for (int k = 0; k < max_code_words; ++k)
        if (needed >> k & 1u) words[k] = hn::GatherIndex(di, code_words + k, first);
}

/// Channel c (kept) of the lanes' level-0 texels from their gathered words: the code as
/// it is (`scaled` false: the caller divides the filtered sum once), or an sRGB colour's
/// linear value from its table (`scaled` true).
HWY_INLINE V code_channel(D d, const SimdLookup& lookup, const VI (&words)[max_code_words], int c, bool& scaled) {
    const DI di;
    scaled = false;
    const int at = lookup.channel_code[c];
    const VI code = hn::And(hn::ShiftRightSame(words[at / 4], 8 * (at % 4)), hn::Set(di, 0xff));
    if (c == 3 || !lookup.srgb) return hn::ConvertTo(d, code);
    scaled = true;
    return hn::GatherIndex(d, lookup.colour_table, code);
}

/// The 32-bit words `needed` (bit k: word k) of the lanes' texels at `index` of a mip
/// array of `pitch` codes a texel. Two words both needed come in one 64-bit element:
/// half the elements to gather, which is what a gather costs.
HWY_INLINE void gather_chain_words(const std::uint16_t* store, std::int32_t pitch, unsigned needed, VI index,
                                   VI (&words)[max_chain_words]) {
    const DI di;
    const auto* store_words = reinterpret_cast<const std::int32_t*>(store);
    const VI first = hn::Mul(index, hn::Set(di, pitch / 2));  // the texel's first word
#if HWY_TARGET == HWY_SCALAR                                  // one lane: no halves
    for (int k = 0; k < max_chain_words; ++k)
        if (needed >> k & 1u) words[k] = hn::GatherIndex(di, store_words + k, first);
#else
    const hn::Repartition<std::int64_t, DI> d64;
    const hn::Half<DI> half;
    const auto* pairs = reinterpret_cast<const std::int64_t*>(store);
    const VI first_pair = hn::Mul(index, hn::Set(di, pitch / 4));
    for (int q = 0; 2 * q < max_chain_words; ++q) {
        const unsigned pair = needed >> (2 * q) & 3u;
        if (pair == 0) continue;
        if (pair != 3u) {
            const int k = 2 * q + (pair == 2u);
            words[k] = hn::GatherIndex(di, store_words + k, first);
            continue;
        }
        const auto lower = hn::GatherIndex(d64, pairs + q, hn::PromoteTo(d64, hn::LowerHalf(half, first_pair)));
        const auto upper = hn::GatherIndex(d64, pairs + q, hn::PromoteTo(d64, hn::UpperHalf(half, first_pair)));
        // Little-endian: an element's first word is its low half.
        words[2 * q] = hn::ConcatEven(di, hn::BitCast(di, upper), hn::BitCast(di, lower));
        words[2 * q + 1] = hn::ConcatOdd(di, hn::BitCast(di, upper), hn::BitCast(di, lower));
    }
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

/// Each lane's mip level (≥ 1): its size, row stride and first texel in the chain.
struct ChainLevel {
    VI width, height, stride, offset;
};

HWY_INLINE ChainLevel chain_level(const SimdLookup& lookup, VI level) {
    const DI di;
    return {
        hn::GatherIndex(di, lookup.level_width.data(), level), hn::GatherIndex(di, lookup.level_height.data(), level),
        hn::GatherIndex(di, lookup.level_stride.data(), level), hn::GatherIndex(di, lookup.level_offset.data(), level)};
}

/// The corners of each lane at its own mip level, as texel indices into the chain.
HWY_INLINE Corners chain_corners(D d, const SimdLookup& lookup, const ChainLevel& at, V u, V v) {
    return corners(d, lookup, at.width, at.height, at.stride, at.offset, u, v);
}

/// The bilinear filter of glm::mix(a, b, t) = a·(1 − t) + b·t, as the scalar filter, on
/// the four corners' values.
HWY_INLINE V bilinear(V a, V b, V e, V f, V tx, V ty, V sx, V sy) {
    const V top = hn::MulAdd(b, tx, hn::Mul(a, sx)), bottom = hn::MulAdd(f, tx, hn::Mul(e, sx));
    return hn::MulAdd(bottom, ty, hn::Mul(top, sy));
}

/// Adds weight · the bilinear lookup of one level at the corners to out (the channels
/// read) for `count` lookups whose texels share one array (group_footprints puts them
/// side by side), each corner's words gathered once for all of them: level 0's 8-bit
/// codes (`level0`) or a mip array's 16-bit ones. Filtered on the codes, then scaled once
/// by the inverse of the largest code (the scalar code divides each texel: a few ulps
/// apart), but for level 0's sRGB colours, read linear from their table; a channel the
/// array does not keep reads 1, as Texture::sample.
template <bool level0>
HWY_INLINE void add_bilinear(D d, const SimdLookup* lookups, const int* members, std::size_t count, const Corners& at,
                             V weight, V (*out)[4]) {
    const DI di;
    const SimdLookup& lead = lookups[members[0]];
    constexpr int codes_per_word = level0 ? 4 : 2;
    unsigned needed = 0;
    for (std::size_t m = 0; m < count; ++m) needed |= texel_words(lookups[members[m]], codes_per_word);
    VI words[4][level0 ? max_code_words : max_chain_words];
    for (auto& corner : words)
        for (VI& w : corner) w = hn::Zero(di);
    for (int k = 0; k < 4; ++k) {
        if constexpr (level0)
            gather_code_words(lead.level0.codes, lead.texel_pitch, needed, at.index[k], words[k]);
        else
            gather_chain_words(lead.chain.mip, lead.texel_pitch, needed, at.index[k], words[k]);
    }
    const V one = hn::Set(d, 1.0f), per_code = hn::Set(d, level0 ? 1.0f / 255.0f : 1.0f / 65535.0f);
    const V sx = hn::Sub(one, at.tx), sy = hn::Sub(one, at.ty);
    for (std::size_t m = 0; m < count; ++m) {
        const SimdLookup& lookup = lookups[members[m]];
        for (int c = 0; c < 4; ++c) {
            if (!(lookup.channels >> c & 1u)) continue;
            const int code = lookup.channel_code[c];
            V value = bilinear(one, one, one, one, at.tx, at.ty, sx, sy);
            if (code >= 0) {
                bool scaled = false;
                const auto channel = [&](int corner) {
                    if constexpr (level0) {
                        return code_channel(d, lookup, words[corner], c, scaled);
                    } else {
                        const VI word = words[corner][code / 2];
                        return hn::ConvertTo(d,
                                             hn::And(hn::ShiftRightSame(word, 16 * (code % 2)), hn::Set(di, 0xffff)));
                    }
                };
                const V a = channel(0), b = channel(1), e = channel(2), f = channel(3);
                value = bilinear(a, b, e, f, at.tx, at.ty, sx, sy);
                if (!scaled) value = hn::Mul(value, per_code);
            }
            out[members[m]][c] = hn::MulAdd(weight, value, out[members[m]][c]);
        }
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
/// other lane (neighbours mostly share a line): a texel's first and last byte, `bytes`
/// on from `base` (a group's texel spans at most two lines). A minified lookup of a
/// large map finds its lines in no cache, and asked for a few rows early they arrive in
/// time (docs/performance.md).
HWY_INLINE void prefetch_texels(D d, const Corners& below, const void* base, std::size_t bytes) {
    const DI di;
    alignas(64) std::int32_t bottom[simd_max_lanes];
    hn::Store(below.index[2], di, bottom);
    for (std::size_t lane = 0; lane < hn::Lanes(d); lane += 2) {
        const std::uint8_t* texel = static_cast<const std::uint8_t*>(base) + std::size_t(bottom[lane]) * bytes;
        __builtin_prefetch(texel);
        if (bytes > 8) __builtin_prefetch(texel + bytes - 1);
    }
}

/// Runs of `members` whose arrays (`array_of` a lookup) are one: f(start, count) for each.
template <typename ArrayOf, typename F>
HWY_INLINE void for_each_array(const SimdLookup* lookups, const int* members, std::size_t count,
                               const ArrayOf& array_of, const F& f) {
    for (std::size_t start = 0, end; start < count; start = end) {
        const void* array = array_of(lookups[members[start]]);
        for (end = start + 1; end < count && array_of(lookups[members[end]]) == array;) ++end;
        f(start, end - start);
    }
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
    const auto lo_is = [&](int level) { return hn::RebindMask(d, hn::Eq(levels.lo, hn::Set(di, level))); };
    const V level0 = hn::IfThenElseZero(lo_is(0), hn::Sub(one, levels.t));
    if (!hn::AllTrue(d, hn::Eq(level0, hn::Zero(d)))) {
        Corners at = level0_corners(d, first, u, v);
        keep_to_reading_lanes(d, level0, at);
        const Corners below = level0_corners(d, first, u_below, v_below);
        const auto codes_of = [](const SimdLookup& l) -> const void* { return l.level0.codes; };
        for_each_array(lookups, members, count, codes_of, [&](std::size_t start, std::size_t n) {
            const SimdLookup& lead = lookups[members[start]];
            prefetch_texels(d, below, lead.level0.codes, std::size_t(lead.texel_pitch));
            add_bilinear<true>(d, lookups, members + start, n, at, level0, out);
        });
    }
    if (!first.chain.mip) return;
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
        const ChainLevel sizes = chain_level(first, level);  // gathered once for both
        Corners at = chain_corners(d, first, sizes, u, v);
        keep_to_reading_lanes(d, weight, at);
        const Corners below = chain_corners(d, first, sizes, u_below, v_below);
        const auto mips_of = [](const SimdLookup& l) -> const void* { return l.chain.mip; };
        for_each_array(lookups, members, count, mips_of, [&](std::size_t start, std::size_t n) {
            const SimdLookup& lead = lookups[members[start]];
            prefetch_texels(d, below, lead.chain.mip, std::size_t(lead.texel_pitch) * 2);
            add_bilinear<false>(d, lookups, members + start, n, at, weight, out);
        });
    }
}

}  // namespace HWY_NAMESPACE
}  // namespace shade
HWY_AFTER_NAMESPACE();

#endif  // SHADE_RENDER_TEXTURE_LANES_INL_H_
