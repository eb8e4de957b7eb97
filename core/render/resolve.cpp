// Compiled once per SIMD target (see core/render/shading_simd.cpp): the one-sample
// resolve writes whole vectors of pixels.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "core/render/resolve.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/highway.h>

#include "core/render/raster.h"
#include "core/render/resolve.h"

#ifndef SHADE_RENDER_RESOLVE_SCALAR_  // once, not per target
#define SHADE_RENDER_RESOLVE_SCALAR_
namespace shade {
namespace {

/// One pixel of resolve_samples: the run of samples k.. that belong to tile pixel p (in
/// sample order), their mean with the background standing in for the rest.
inline glm::vec4 resolve_pixel(const std::int32_t* pixel_of, const float* r, const float* g, const float* b,
                               std::size_t count, std::size_t& k, std::int32_t p, int samples,
                               const glm::vec4& background) {
    glm::vec3 sum(0.0f);
    int covered = 0;
    for (; k < count && pixel_of[k] == p; ++k, ++covered) sum += glm::vec3(r[k], g[k], b[k]);
    if (covered == 0) return background;
    const float inv_samples = 1.0f / float(samples);
    const float uncovered = float(samples - covered);
    const glm::vec3 rgb = (sum + uncovered * glm::vec3(background)) * inv_samples;
    return glm::vec4(rgb, (float(covered) + uncovered * background.a) * inv_samples);
}

}  // namespace
}  // namespace shade
#endif

HWY_BEFORE_NAMESPACE();
namespace shade {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

/// resolve_one_sample_scalar's pixels, a vector of them at a time where a row's pixels
/// are all seen (their colours consecutive) or all background.
void ResolveOneSample(const std::int32_t* owner, const float* r, const float* g, const float* b, const TileBounds& tile,
                      const glm::vec4& background, Image& image) {
    const hn::ScalableTag<float> d;
    const hn::RebindToSigned<decltype(d)> di;
    const int lanes = int(hn::Lanes(d));
    const auto one = hn::Set(d, 1.0f);
    const auto bg_r = hn::Set(d, background.r), bg_g = hn::Set(d, background.g), bg_b = hn::Set(d, background.b),
               bg_a = hn::Set(d, background.a);
    const int width = tile.x1 - tile.x0 + 1;
    std::size_t k = 0;
    const auto pixel = [&](std::int32_t seen_by) {
        if (seen_by < 0) return background;
        const glm::vec4 colour(r[k], g[k], b[k], 1.0f);
        ++k;
        return colour;
    };
    for (int y = tile.y0; y <= tile.y1; ++y) {
        const std::int32_t* row = owner + std::size_t((y - tile.y0) * tile_size);
        glm::vec4* out = &image.at(tile.x0, y);
        int dx = 0;
        for (; dx + lanes <= width; dx += lanes) {
            const auto seen = hn::Gt(hn::LoadU(di, row + dx), hn::Set(di, -1));
            float* const rgba = &out[dx].x;
            if (hn::AllTrue(di, seen)) {
                hn::StoreInterleaved4(hn::LoadU(d, r + k), hn::LoadU(d, g + k), hn::LoadU(d, b + k), one, d, rgba);
                k += std::size_t(lanes);
            } else if (hn::AllFalse(di, seen)) {
                hn::StoreInterleaved4(bg_r, bg_g, bg_b, bg_a, d, rgba);
            } else {
                for (int l = dx; l < dx + lanes; ++l) out[l] = pixel(row[l]);
            }
        }
        for (; dx < width; ++dx) out[dx] = pixel(row[dx]);
    }
}

/// resolve_samples: at 4 samples a pixel, a vector of whole pixels at a time where each has
/// its 4 samples (a 128-bit block a pixel; each sum made in the scalar loop's order), the
/// scalar pixel elsewhere.
void ResolveSamples(const std::int32_t* pixel_of, const float* r, const float* g, const float* b, std::size_t count,
                    int samples, const TileBounds& tile, const glm::vec4& background, Image& image) {
    const hn::ScalableTag<float> d;
    const hn::RebindToSigned<decltype(d)> di;
    const std::size_t lanes = hn::Lanes(d);
    const bool blocks = samples == 4 && lanes % 4 == 0;
    const std::size_t pixels_per_vector = lanes / 4;
    const auto pixel_of_lane = hn::ShiftRight<2>(hn::Iota(di, 0));  // lane l's pixel: l / 4
    const float inv_samples = 1.0f / float(samples);
    const auto zero = hn::Zero(d), inv = hn::Set(d, inv_samples);
    // uncovered · background with uncovered = 0, as the scalar formula adds it.
    const auto none_r = hn::Set(d, 0.0f * background.r), none_g = hn::Set(d, 0.0f * background.g),
               none_b = hn::Set(d, 0.0f * background.b);
    const float alpha = (4.0f + 0.0f * background.a) * inv_samples;
    alignas(64) float mean[3][hn::MaxLanes(d)];
    std::size_t k = 0;
    for (int y = tile.y0; y <= tile.y1; ++y) {
        glm::vec4* out = &image.at(tile.x0, y);
        const auto row = std::int32_t((y - tile.y0) * tile_size);
        for (int x = tile.x0; x <= tile.x1;) {
            const auto p = row + std::int32_t(x - tile.x0);
            if (blocks && x + int(pixels_per_vector) - 1 <= tile.x1 && k + lanes <= count &&
                hn::AllTrue(di, hn::Eq(hn::LoadU(di, pixel_of + k), hn::Add(pixel_of_lane, hn::Set(di, p))))) {
                const auto mean_of = [&](const float* channel, hn::Vec<decltype(d)> none, float* to) {
                    const auto v = hn::LoadU(d, channel + k);
#if HWY_TARGET == HWY_SCALAR  // one lane: never a whole pixel (blocks is false)
                    hn::Store(v, d, to), (void)none, (void)zero, (void)inv;
#else
                    auto sum = hn::Add(zero, hn::Broadcast<0>(v));
                    sum = hn::Add(sum, hn::Broadcast<1>(v));
                    sum = hn::Add(sum, hn::Broadcast<2>(v));
                    sum = hn::Add(sum, hn::Broadcast<3>(v));
                    hn::Store(hn::Mul(hn::Add(sum, none), inv), d, to);
#endif
                };
                mean_of(r, none_r, mean[0]), mean_of(g, none_g, mean[1]), mean_of(b, none_b, mean[2]);
                for (std::size_t q = 0; q < pixels_per_vector; ++q)
                    out[x - tile.x0 + int(q)] = glm::vec4(mean[0][4 * q], mean[1][4 * q], mean[2][4 * q], alpha);
                k += lanes;
                x += int(pixels_per_vector);
                continue;
            }
            out[x - tile.x0] = resolve_pixel(pixel_of, r, g, b, count, k, p, samples, background);
            ++x;
        }
    }
}

}  // namespace HWY_NAMESPACE
}  // namespace shade
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace shade {

HWY_EXPORT(ResolveOneSample);
HWY_EXPORT(ResolveSamples);

void resolve_one_sample(const std::int32_t* owner, const float* r, const float* g, const float* b,
                        const TileBounds& tile, const glm::vec4& background, Image& image) {
    HWY_DYNAMIC_DISPATCH(ResolveOneSample)(owner, r, g, b, tile, background, image);
}

void resolve_one_sample_scalar(const std::int32_t* owner, const float* r, const float* g, const float* b,
                               const TileBounds& tile, const glm::vec4& background, Image& image) {
    const int width = tile.x1 - tile.x0 + 1;
    std::size_t k = 0;
    for (int y = tile.y0; y <= tile.y1; ++y) {
        const std::int32_t* row = owner + std::size_t((y - tile.y0) * tile_size);
        glm::vec4* out = &image.at(tile.x0, y);
        for (int dx = 0; dx < width; ++dx) {
            if (row[dx] < 0) {
                out[dx] = background;
            } else {
                out[dx] = glm::vec4(r[k], g[k], b[k], 1.0f);
                ++k;
            }
        }
    }
}

void resolve_samples(const std::int32_t* pixel_of, const float* r, const float* g, const float* b, std::size_t count,
                     int samples, const TileBounds& tile, const glm::vec4& background, Image& image) {
    HWY_DYNAMIC_DISPATCH(ResolveSamples)(pixel_of, r, g, b, count, samples, tile, background, image);
}

void resolve_samples_scalar(const std::int32_t* pixel_of, const float* r, const float* g, const float* b,
                            std::size_t count, int samples, const TileBounds& tile, const glm::vec4& background,
                            Image& image) {
    // The samples come in pixel order (a tile row's pixels, each pixel's samples): one
    // pass, each pixel summing its own run, with no per-tile sums to clear and scatter into.
    std::size_t k = 0;
    for (int y = tile.y0; y <= tile.y1; ++y) {
        glm::vec4* out = &image.at(tile.x0, y);
        for (int x = tile.x0; x <= tile.x1; ++x) {
            const auto p = std::int32_t((y - tile.y0) * tile_size + (x - tile.x0));
            out[x - tile.x0] = resolve_pixel(pixel_of, r, g, b, count, k, p, samples, background);
        }
    }
}

}  // namespace shade
#endif  // HWY_ONCE
