// A tile's resolve (core/render/resolve.h): every pixel written once, seen samples in row
// order at one sample per pixel, and the mean with the background standing in for
// uncovered samples at several.
#include "core/render/resolve.h"

#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/render/raster.h"
#include "core/render/shading_simd.h"

namespace shade {
namespace {

const glm::vec4 background(0.1f, 0.2f, 0.3f, 0.5f);

TEST(Resolve, OneSamplePerPixelWritesSeenSamplesInRowOrderAndTheBackgroundElsewhere) {
    Image image(70, 70, glm::vec4(-1.0f));  // a partial tile at (64, 64): 6 × 6 pixels
    std::vector<std::int32_t> owner(std::size_t(tile_size * tile_size), -1);
    const TileBounds tile{64, 64, 69, 69};
    owner[0] = 5;                  // (64, 64)
    owner[3] = 5;                  // (67, 64)
    owner[2 * tile_size + 5] = 9;  // (69, 66)
    const float r[] = {1, 2, 3}, g[] = {4, 5, 6}, b[] = {7, 8, 9};
    resolve_one_sample(owner.data(), r, g, b, tile, background, image);
    EXPECT_EQ(image.at(64, 64), glm::vec4(1, 4, 7, 1));
    EXPECT_EQ(image.at(67, 64), glm::vec4(2, 5, 8, 1));
    EXPECT_EQ(image.at(69, 66), glm::vec4(3, 6, 9, 1));
    EXPECT_EQ(image.at(65, 64), background);
    EXPECT_EQ(image.at(69, 69), background);
    EXPECT_EQ(image.at(63, 63), glm::vec4(-1.0f));  // outside the tile: untouched
}

/// The SIMD resolve against the scalar one on every target, over tiles whose rows are
/// all seen, all empty and mixed, full and partial.
TEST(Resolve, OneSamplePerPixelInLanesIsTheScalarResolveOnEveryTarget) {
    std::mt19937 rng(9);
    for (std::int64_t target : simd_targets_available()) {
        use_simd_target(target);
        for (const TileBounds tile : {TileBounds{0, 0, 63, 63}, TileBounds{64, 0, 69, 40}, TileBounds{0, 64, 40, 69}}) {
            std::vector<std::int32_t> owner(std::size_t(tile_size * tile_size), -1);
            std::vector<float> r, g, b;
            for (int y = 0; y <= tile.y1 - tile.y0; ++y) {
                const int kind = int(rng() % 3);  // all seen, all empty, mixed
                for (int x = 0; x <= tile.x1 - tile.x0; ++x) {
                    if (kind == 1 || (kind == 2 && rng() % 2)) continue;
                    owner[std::size_t(y * tile_size + x)] = int(rng() % 100);
                    r.push_back(float(rng() % 1000)), g.push_back(float(rng() % 1000)),
                        b.push_back(float(rng() % 1000));
                }
            }
            Image lanes(70, 70, glm::vec4(-1.0f)), scalar(70, 70, glm::vec4(-1.0f));
            resolve_one_sample(owner.data(), r.data(), g.data(), b.data(), tile, background, lanes);
            resolve_one_sample_scalar(owner.data(), r.data(), g.data(), b.data(), tile, background, scalar);
            for (std::size_t i = 0; i < lanes.pixels.size(); ++i)
                ASSERT_EQ(lanes.pixels[i], scalar.pixels[i]) << simd_target_name(target) << " pixel " << i;
        }
    }
    use_simd_target(0);
}

/// The multisample resolve in lanes against the scalar one on every target, at 4 samples a
/// pixel (whole pixels a vector where each has its 4) and at 2, 9 and 16 (the scalar pixels):
/// tiles with pixels fully, partly and not covered, full and partial.
TEST(Resolve, SeveralSamplesInLanesAreTheScalarResolveOnEveryTarget) {
    std::mt19937 rng(13);
    const glm::vec4 dark_background(-0.5f, 0.25f, 0.0f, 0.0f);  // a negative channel: 0 · it is −0
    for (std::int64_t target : simd_targets_available()) {
        use_simd_target(target);
        for (int samples : {2, 4, 9, 16}) {
            for (const TileBounds tile : {TileBounds{0, 0, 63, 63}, TileBounds{64, 0, 69, 40}}) {
                for (const glm::vec4& bg : {background, dark_background}) {
                    std::vector<std::int32_t> pixel_of;
                    std::vector<float> r, g, b;
                    for (int y = 0; y <= tile.y1 - tile.y0; ++y) {
                        for (int x = 0; x <= tile.x1 - tile.x0; ++x) {
                            const unsigned kind = rng() % 4;  // all, none, some of its samples
                            for (int s = 0; s < samples; ++s) {
                                if (kind == 1 || (kind == 2 && rng() % 2)) continue;
                                pixel_of.push_back(y * tile_size + x);
                                r.push_back(float(rng() % 1000) / 7.0f), g.push_back(float(rng() % 1000) / 3.0f);
                                b.push_back(-float(rng() % 1000) / 11.0f);
                            }
                        }
                    }
                    Image lanes(70, 70, glm::vec4(-1.0f)), scalar(70, 70, glm::vec4(-1.0f));
                    resolve_samples(pixel_of.data(), r.data(), g.data(), b.data(), pixel_of.size(), samples, tile, bg,
                                    lanes);
                    resolve_samples_scalar(pixel_of.data(), r.data(), g.data(), b.data(), pixel_of.size(), samples,
                                           tile, bg, scalar);
                    ASSERT_EQ(
                        std::memcmp(lanes.pixels.data(), scalar.pixels.data(), lanes.pixels.size() * sizeof(glm::vec4)),
                        0)
                        << simd_target_name(target) << " " << samples << " spp";
                }
            }
        }
    }
    use_simd_target(0);
}

TEST(Resolve, SeveralSamplesAverageWithTheBackgroundForUncoveredOnes) {
    Image image(64, 64, glm::vec4(-1.0f));
    const TileBounds tile{0, 0, 63, 63};
    // Pixel (2, 1): three of four samples seen; pixel (0, 0): all four.
    const std::int32_t pixel_of[] = {0, 0, 0, 0, tile_size + 2, tile_size + 2, tile_size + 2};
    const float r[] = {1, 1, 1, 1, 0.4f, 0.4f, 0.4f}, g[] = {0, 0, 0, 0, 0, 0, 0}, b[] = {0, 0, 0, 0, 0.8f, 0.8f, 0.8f};
    resolve_samples(pixel_of, r, g, b, 7, 4, tile, background, image);
    EXPECT_EQ(image.at(0, 0), glm::vec4(1, 0, 0, 1));
    const glm::vec4 p = image.at(2, 1);
    EXPECT_FLOAT_EQ(p.r, (3 * 0.4f + 0.1f) / 4);
    EXPECT_FLOAT_EQ(p.g, 0.2f / 4);
    EXPECT_FLOAT_EQ(p.b, (3 * 0.8f + 0.3f) / 4);
    EXPECT_FLOAT_EQ(p.a, (3 + 0.5f) / 4);  // the covered share, and the background's alpha for the rest
    EXPECT_EQ(image.at(5, 5), background);
}

}  // namespace
}  // namespace shade
