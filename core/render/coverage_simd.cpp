// Compiled once per SIMD target (see core/render/shading_simd.cpp). Lanes are consecutive
// pixels of a row (or, with several samples a pixel, consecutive samples of consecutive
// pixels): the edge functions step by whole vectors along the row, and only a vector
// with a covered lane computes depths.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "core/render/coverage_simd.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/cache_control.h>
#include <hwy/highway.h>

#include "core/render/coverage_simd.h"

#include <algorithm>

HWY_BEFORE_NAMESPACE();
namespace shade {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

constexpr std::size_t prefetch_distance = 8;

/// The depth test of a run at S samples a pixel: a vector holds lanes / S whole pixels,
/// lane l pixel l / S's sample l % S, so its depth and owner entries are consecutive.
/// Each lane's edge function is the exact integer cover_tile computes for its sample,
/// and its position the double cover_samples gives screen_weights (x + o.x / 256: sums
/// of multiples of 1/256 below 2^14, exact in any order), so the result is the scalar
/// loop's bit for bit.
std::uint64_t CoverOpaqueSamples(const OpaqueRun& run, const DepthTile& tile) {
    const hn::ScalableTag<double> dd;
    const hn::RebindToSigned<decltype(dd)> di;
    const hn::Rebind<std::int32_t, decltype(dd)> d32;
    using VI = hn::Vec<decltype(di)>;
    using VD = hn::Vec<decltype(dd)>;
    const std::size_t lanes = hn::Lanes(dd), samples = std::size_t(tile.samples);
    const std::size_t pixels_per_vector = lanes / samples;
    // Each lane's sample: its position in pixels from the corner of the vector's first
    // pixel, and the same in subpixels (integers below 2^13, exact in double).
    alignas(64) double lane_sx[64], lane_sy[64], lane_ox[64], lane_oy[64];
    for (std::size_t l = 0; l < lanes; ++l) {
        const glm::i64vec2 o = tile.offsets[l % samples];
        lane_sx[l] = double(l / samples) + double(o.x) / double(subpixel_one);
        lane_sy[l] = double(o.y) / double(subpixel_one);
        lane_ox[l] = double(o.x + std::int64_t(l / samples) * subpixel_one);
        lane_oy[l] = double(o.y);
    }
    const VD sample_x = hn::Load(dd, lane_sx), sample_y = hn::Load(dd, lane_sy);
    const VD offset_x = hn::Load(dd, lane_ox), offset_y = hn::Load(dd, lane_oy);
    std::uint64_t covered = 0;
    alignas(8) std::uint8_t mask_bits[8];
    for (std::size_t n = 0; n < run.count; ++n) {
        if (n + prefetch_distance < run.count) {
            const TriangleRecord& ahead = run.triangles[run.list[n + prefetch_distance]];
            for (std::uint32_t i : ahead.vertices) {
                hwy::Prefetch(&run.vertices[i]);
                if (run.attributes)
                    hwy::Prefetch(static_cast<const char*>(run.attributes) + std::size_t(i) * run.attribute_stride);
            }
        }
        const TriangleRecord& r = run.triangles[run.list[n]];
        const int x0 = std::max(r.min_x, tile.x0), x1 = std::min(r.max_x, tile.x1);
        const int y0 = std::max(r.min_y, tile.y0), y1 = std::min(r.max_y, tile.y1);
        if (x0 > x1 || y0 > y1) continue;
        const ScreenVertex* v[3] = {&run.vertices[r.vertices[0]], &run.vertices[r.vertices[1]],
                                    &run.vertices[r.vertices[2]]};
        // The edge functions at the corner of pixel (x0, y0); each lane adds its sample's
        // offset and its pixel's step.
        std::int64_t row[3], step_y[3];
        VI step_vector[3], e_start[3];
        const std::int64_t px = std::int64_t(x0) * subpixel_one, py = std::int64_t(y0) * subpixel_one;
        const WeightTriangle weights = weight_triangle(r, run.vertices);
        const std::array<double, 3>&fx = weights.fx, &fy = weights.fy;
        double ex[3], ey[3];
        for (int i = 0; i < 3; ++i) {
            const int a = (i + 1) % 3, b = (i + 2) % 3;
            const std::int64_t dx = std::int64_t(v[b]->x) - v[a]->x, dy = std::int64_t(v[b]->y) - v[a]->y;
            const bool top_left = dy < 0 || (dy == 0 && dx > 0);
            row[i] = dx * (py - v[a]->y) - dy * (px - v[a]->x) - (top_left ? 0 : 1);
            // dx·o_y − dy·o_x through double: exact, each product below 2^45.
            e_start[i] = hn::ConvertTo(
                di, hn::Sub(hn::Mul(hn::Set(dd, double(dx)), offset_y), hn::Mul(hn::Set(dd, double(dy)), offset_x)));
            step_vector[i] = hn::Set(di, std::int64_t(pixels_per_vector) * -dy * subpixel_one);
            step_y[i] = dx * subpixel_one;
            ex[i] = fx[b] - fx[a];
            ey[i] = fy[b] - fy[a];
        }
        const VD inv = hn::Set(dd, 1.0 / weights.area2);
        const std::int32_t id = std::int32_t(run.list[n]);
        for (int y = y0; y <= y1; ++y) {
            VI e0 = hn::Add(hn::Set(di, row[0]), e_start[0]);
            VI e1 = hn::Add(hn::Set(di, row[1]), e_start[1]);
            VI e2 = hn::Add(hn::Set(di, row[2]), e_start[2]);
            const VD sy = hn::Add(hn::Set(dd, double(y)), sample_y);
            for (int x = x0; x <= x1; x += int(pixels_per_vector)) {
                const auto inside = hn::And(hn::Gt(hn::Or(hn::Or(e0, e1), e2), hn::Set(di, std::int64_t(-1))),
                                            hn::FirstN(di, std::size_t(x1 - x + 1) * samples));
                {  // no branch on the masks: at a few samples a triangle they mispredicted
                    covered += hn::CountTrue(di, inside);
                    const VD sx = hn::Add(hn::Set(dd, double(x)), sample_x);
                    VD w[3];
                    for (int i = 0; i < 3; ++i) {
                        const int a = (i + 1) % 3;
                        const VD e = hn::Sub(hn::Mul(hn::Set(dd, ex[i]), hn::Sub(sy, hn::Set(dd, fy[a]))),
                                             hn::Mul(hn::Set(dd, ey[i]), hn::Sub(sx, hn::Set(dd, fx[a]))));
                        w[i] = hn::Mul(e, inv);
                    }
                    const VD z =
                        hn::Add(hn::Add(hn::Mul(w[0], hn::Set(dd, v[0]->z)), hn::Mul(w[1], hn::Set(dd, v[1]->z))),
                                hn::Mul(w[2], hn::Set(dd, v[2]->z)));
                    const std::size_t k = std::size_t((y - tile.y0) * tile_size + (x - tile.x0)) * samples;
                    const auto nearer = hn::And(hn::RebindMask(dd, inside), hn::Lt(z, hn::LoadU(dd, tile.depth + k)));
                    hn::BlendedStore(z, nearer, dd, tile.depth + k);
                    hn::StoreMaskBits(dd, nearer, mask_bits);
                    hn::BlendedStore(hn::Set(d32, id), hn::LoadMaskBits(d32, mask_bits), d32, tile.owner + k);
                }
                e0 = hn::Add(e0, step_vector[0]);
                e1 = hn::Add(e1, step_vector[1]);
                e2 = hn::Add(e2, step_vector[2]);
            }
            for (int i = 0; i < 3; ++i) row[i] += step_y[i];
        }
    }
    return covered;
}

std::size_t DoubleLanes() { return hn::Lanes(hn::ScalableTag<double>()); }

std::uint64_t CoverOpaque(const OpaqueRun& run, const DepthTile& tile) {
    // One sample a pixel is the pixel centre: the same integers and doubles as cover_tile
    // and screen_weights at (x + 0.5, y + 0.5), summed in another order but exactly.
    static constexpr glm::i64vec2 centre{subpixel_one / 2, subpixel_one / 2};
    if (tile.samples == 1 && !tile.offsets) {
        DepthTile at_centre = tile;
        at_centre.offsets = &centre;
        return CoverOpaqueSamples(run, at_centre);
    }
    return CoverOpaqueSamples(run, tile);
}

}  // namespace HWY_NAMESPACE
}  // namespace shade
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace shade {

HWY_EXPORT(CoverOpaque);
HWY_EXPORT(DoubleLanes);

std::uint64_t cover_opaque_simd(const OpaqueRun& run, const DepthTile& tile) {
    return HWY_DYNAMIC_DISPATCH(CoverOpaque)(run, tile);
}

bool cover_opaque_simd_takes(int samples) {
    const std::size_t lanes = HWY_DYNAMIC_DISPATCH(DoubleLanes)();
    return samples == 1 || (samples > 1 && std::size_t(samples) <= lanes && lanes % std::size_t(samples) == 0);
}

}  // namespace shade
#endif  // HWY_ONCE
