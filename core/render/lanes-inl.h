// Lane helpers shared by the Highway files of core/render/ (shading_simd.cpp,
// surface_simd.cpp): included once per SIMD target after foreach_target.h, as Highway's
// -inl.h headers are (the guard flips with HWY_TARGET_TOGGLE).
#if defined(SHADE_RENDER_LANES_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SHADE_RENDER_LANES_INL_H_
#undef SHADE_RENDER_LANES_INL_H_
#else
#define SHADE_RENDER_LANES_INL_H_
#endif

#include <cstdint>
#include <vector>

#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace shade {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<float>;
using V = hn::Vec<D>;
using DI = hn::RebindToSigned<D>;
using VI = hn::Vec<DI>;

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

/// The lanes' triangle data: take(vector, field) gives each lane field[its triangle's
/// slot]. Neighbouring samples see a few triangles, and a tile numbers its triangles as
/// it first sees them, so the lanes' slots mostly lie within two vectors' width: then a
/// field is two loads and table lookups (the field arrays are padded for the reads past
/// the last slot: lane_table_padding). Otherwise one triangle at a time, a broadcast and
/// a blend per field (gathers were most of ShadeSamples' time, and the per-triangle
/// broadcasts were, at 3 to 8 triangles a vector, before the lookups). Either way each
/// lane gets exactly its triangle's values.
template <class Fields>
HWY_INLINE void fetch_triangle_fields(D d, VI t, std::int32_t* ids, const Fields& fields) {
    const DI di;
    const auto lanes = std::int32_t(hn::Lanes(d));
    const std::int32_t lo = hn::GetLane(hn::MinOfLanes(di, t)), hi = hn::GetLane(hn::MaxOfLanes(di, t));
    if (lo == hi) {
        fields([&](V& v, const std::vector<float>& field) { v = hn::Set(d, field[std::size_t(lo)]); });
        return;
    }
    const VI offset = hn::Sub(t, hn::Set(di, lo));
    if (hi - lo < lanes) {
        const auto index = hn::IndicesFromVec(d, offset);
        fields([&](V& v, const std::vector<float>& field) {
            v = hn::TableLookupLanes(hn::LoadU(d, field.data() + lo), index);
        });
        return;
    }
    if (hi - lo < 2 * lanes) {
        const auto index = hn::IndicesFromVec(d, hn::And(offset, hn::Set(di, lanes - 1)));
        const auto upper = hn::RebindMask(d, hn::Gt(offset, hn::Set(di, lanes - 1)));
        fields([&](V& v, const std::vector<float>& field) {
            v = hn::IfThenElse(upper, hn::TableLookupLanes(hn::LoadU(d, field.data() + lo + lanes), index),
                               hn::TableLookupLanes(hn::LoadU(d, field.data() + lo), index));
        });
        return;
    }
    hn::Store(t, di, ids);
    auto remaining = hn::FirstN(d, hn::Lanes(d));
    for (intptr_t lane; (lane = hn::FindFirstTrue(d, remaining)) >= 0;) {
        const std::size_t id = std::size_t(ids[lane]);
        const auto mine = hn::RebindMask(d, hn::Eq(t, hn::Set(di, ids[lane])));
        const bool first = lane == 0;
        fields([&](V& v, const std::vector<float>& field) {
            v = first ? hn::Set(d, field[id]) : hn::IfThenElse(mine, hn::Set(d, field[id]), v);
        });
        remaining = hn::AndNot(mine, remaining);
    }
}

/// The interpolation weights q_k / Σ q at the lanes' (x, y) from the planes
/// q_k = a_k·x + b_k·y + c_k (edge functions times 1/w: perspective-correct).
HWY_INLINE void plane_weights(const V (&a)[3], const V (&b)[3], const V (&c)[3], V x, V y, V (&q)[3]) {
    for (int k = 0; k < 3; ++k) q[k] = hn::MulAdd(a[k], x, hn::MulAdd(b[k], y, c[k]));
    const V inv = hn::Div(hn::Set(D(), 1.0f), hn::Add(q[0], hn::Add(q[1], q[2])));
    for (V& qk : q) qk = hn::Mul(qk, inv);
}

}  // namespace HWY_NAMESPACE
}  // namespace shade
HWY_AFTER_NAMESPACE();

#endif  // SHADE_RENDER_LANES_INL_H_
