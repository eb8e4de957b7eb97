#include "core/scene/texture.h"

#include <gtest/gtest.h>

#include "core/output/colour.h"

namespace shade {
namespace {

Texture checker(Sampler s) {
    // 4×4, texel (x, y) white when x + y is even, black otherwise; alpha 128.
    std::vector<std::uint8_t> rgba;
    for (int y = 0; y < 4; ++y) {
        for (int x = 0; x < 4; ++x) {
            const std::uint8_t v = (x + y) % 2 == 0 ? 255 : 0;
            rgba.insert(rgba.end(), {v, v, v, 128});
        }
    }
    return Texture::from_srgb8("checker", 4, 4, rgba.data(), s);
}

TEST(Texture, DecodesSrgbButNotAlpha) {
    std::uint8_t texel[4] = {188, 188, 188, 188};
    const Texture t = Texture::from_srgb8("grey", 1, 1, texel, Sampler{});
    EXPECT_NEAR(t.levels[0].texels[0].r, srgb_decode(188.0f / 255.0f), 1e-6f);
    EXPECT_NEAR(t.levels[0].texels[0].a, 188.0f / 255.0f, 1e-6f);
}

TEST(Texture, NearestAndWrapModes) {
    Sampler s;
    s.mag = Filter::nearest;
    s.mipmaps = false;
    s.min = Filter::nearest;
    Texture t = checker(s);
    EXPECT_EQ(t.sample_level({0.1f, 0.1f}, 0, Filter::nearest).r, 1.0f);
    EXPECT_EQ(t.sample_level({0.3f, 0.1f}, 0, Filter::nearest).r, 0.0f);
    EXPECT_EQ(t.sample_level({1.1f, 0.1f}, 0, Filter::nearest).r, 1.0f);  // repeat
    t.sampler.wrap_s = Wrap::clamp_to_edge;
    EXPECT_EQ(t.sample_level({1.3f, 0.1f}, 0, Filter::nearest).r, 0.0f);  // last column: x = 3, y = 0
    t.sampler.wrap_s = Wrap::mirrored_repeat;
    EXPECT_EQ(t.sample_level({1.1f, 0.1f}, 0, Filter::nearest).r, 0.0f);  // mirrored: x = 3
}

TEST(Texture, BilinearBetweenTexelCentres) {
    Texture t = checker(Sampler{});
    // Half-way between texel centres (0,0) white and (1,0) black.
    EXPECT_NEAR(t.sample_level({0.25f, 0.125f}, 0, Filter::linear).r, 0.5f, 1e-6f);
}

TEST(Texture, MipChainAveragesInLinearLight) {
    const Texture t = checker(Sampler{});
    ASSERT_EQ(t.levels.size(), 3u);
    EXPECT_NEAR(t.levels[2].texels[0].r, 0.5f, 1e-6f);
    // A minified lookup (derivative of 4 texels per pixel) reads the averaged level.
    EXPECT_NEAR(t.sample({0.5f, 0.5f}, {1.0f, 0.0f}, {0.0f, 1.0f}).r, 0.5f, 1e-6f);
}

}  // namespace
}  // namespace shade
