#include "core/scene/texture.h"

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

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
    EXPECT_NEAR(t.texel(0, 0, 0).r, srgb_decode(188.0f / 255.0f), 1e-6f);
    EXPECT_NEAR(t.texel(0, 0, 0).a, 188.0f / 255.0f, 1e-6f);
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

TEST(Texture, CoordinatesFarOutsideOrNotFiniteReadATexelOfTheLevel) {
    // A texture transform's offset of 1e30 once overflowed the conversion to int (UBSan).
    for (const Wrap wrap : {Wrap::repeat, Wrap::clamp_to_edge, Wrap::mirrored_repeat}) {
        for (const Filter filter : {Filter::nearest, Filter::linear}) {
            Texture t = checker(Sampler{});
            t.sampler.wrap_s = t.sampler.wrap_t = wrap;
            for (const float u : {1e30f, -1e30f, 3e9f, std::numeric_limits<float>::infinity(),
                                  std::numeric_limits<float>::quiet_NaN()}) {
                const glm::vec4 c = t.sample_level({u, u}, 0, filter);
                EXPECT_TRUE(std::isfinite(c.r) && c.r >= 0.0f && c.r <= 1.0f) << u;
            }
        }
    }
    Texture clamped = checker(Sampler{});
    clamped.sampler.wrap_s = clamped.sampler.wrap_t = Wrap::clamp_to_edge;
    EXPECT_EQ(clamped.sample_level({1e30f, 0.1f}, 0, Filter::nearest),
              clamped.sample_level({0.99f, 0.1f}, 0, Filter::nearest));
}

TEST(Texture, BilinearBetweenTexelCentres) {
    Texture t = checker(Sampler{});
    // Half-way between texel centres (0,0) white and (1,0) black.
    EXPECT_NEAR(t.sample_level({0.25f, 0.125f}, 0, Filter::linear).r, 0.5f, 1e-6f);
}

TEST(Texture, MipChainAveragesInLinearLight) {
    const Texture t = checker(Sampler{});
    ASSERT_EQ(t.levels.size(), 3u);
    EXPECT_NEAR(t.texel(2, 0, 0).r, 0.5f, mip_tolerance);  // its 16-bit code's half step
    // A minified lookup (derivative of 4 texels per pixel) reads the averaged level.
    EXPECT_NEAR(t.sample({0.5f, 0.5f}, {1.0f, 0.0f}, {0.0f, 1.0f}).r, 0.5f, mip_tolerance);
}

TEST(Texture, Level0KeepsTheImagesCodesAndReadsTheSameFloatsADecodeToFloatWould) {
    // 16 bits and 8, grey, grey + alpha, RGB and RGBA: every texel read is what decoding
    // each code (from sRGB or as data) gives, and 8-bit RGBA costs 4 bytes a texel (a mip's, 8).
    for (int bits : {8, 16}) {
        for (int channels : {1, 2, 3, 4}) {
            for (bool srgb : {true, false}) {
                const int w = 5, h = 3;
                std::vector<std::uint8_t> data;
                for (int i = 0; i < w * h * channels; ++i) {
                    const unsigned code = bits == 8 ? unsigned(i * 37 % 256) : unsigned(i * 2731 % 65536);
                    data.push_back(std::uint8_t(code & 0xff));
                    if (bits == 16) data.push_back(std::uint8_t(code >> 8));
                }
                const Texture t = Texture::from_pixels("t", w, h, data.data(), channels, bits, srgb, Sampler{});
                const float top = bits == 8 ? 255.0f : 65535.0f;
                auto code = [&](int texel, int k) {
                    const std::size_t at = std::size_t(texel * channels + k);
                    return bits == 8 ? float(data[at])
                                     : float(unsigned(data[2 * at]) | unsigned(data[2 * at + 1]) << 8);
                };
                for (int i = 0; i < w * h; ++i) {
                    const glm::vec4 got = t.texel(0, i % w, i / w);
                    for (int k = 0; k < 3; ++k) {
                        const float v = code(i, channels <= 2 ? 0 : k) / top;
                        EXPECT_EQ(got[k], srgb ? srgb_decode(v) : v) << bits << " " << channels << " " << k;
                    }
                    const float alpha = channels == 2 ? code(i, 1) / top : channels == 4 ? code(i, 3) / top : 1.0f;
                    EXPECT_EQ(got.a, alpha);
                }
            }
        }
    }
    std::vector<std::uint8_t> big(256 * 256 * 4, 7);
    const Texture t = Texture::from_pixels("big", 256, 256, big.data(), 4, 8, true, Sampler{});
    // The codes, then the mips: levels of 64 texels or more have rows a line longer (mip_stride).
    EXPECT_EQ(
        t.memory_bytes(),
        256u * 256u * 4u + (136u * 128u + 72u * 64u + 32u * 32u + 16u * 16u + 8u * 8u + 4u * 4u + 2u * 2u + 1u) * 8u);
    EXPECT_GE(texture_bytes(256, 256, 8), t.memory_bytes());
}

TEST(Texture, MipsBuiltInParallelBandsAreTheMeanOfEach2x2InLinearLight) {
    // Odd and one-texel sides, 8 and 16 bits, sRGB and data, one thread and three: every
    // mip texel is the four-texel float mean of the level above (the float means, summed
    // in one order, clamped at a side of one) within mip_tolerance, its 16-bit code's half
    // step, and the threads and bands cannot change a bit.
    for (int bits : {8, 16}) {
        for (auto [w, h] : {std::pair{301, 77}, std::pair{64, 1}, std::pair{1, 9}, std::pair{130, 130}}) {
            std::vector<std::uint8_t> data;
            for (int i = 0; i < w * h * 4; ++i) {
                const unsigned code = unsigned(i) * 2654435761u >> (bits == 8 ? 24 : 16);
                data.push_back(std::uint8_t(code & 0xff));
                if (bits == 16) data.push_back(std::uint8_t(code >> 8));
            }
            for (bool srgb : {true, false}) {
                const Texture serial = Texture::from_pixels("t", w, h, data.data(), 4, bits, srgb, Sampler{});
                std::vector<Texture> parallel(3, Texture::without_mips("t", serial.codes, srgb, Sampler{}));
                std::vector<Texture*> all;
                for (Texture& t : parallel) all.push_back(&t);
                build_mip_levels(all, 3);
                std::vector<glm::vec4> above_means = serial.level_texels(0);  // level 0 is exact
                for (std::size_t level = 1; level < serial.levels.size(); ++level) {
                    const MipLevel& m = serial.levels[level];
                    const MipLevel& above = serial.levels[level - 1];
                    ASSERT_EQ(m.width, std::max(1, above.width / 2));
                    ASSERT_EQ(m.height, std::max(1, above.height / 2));
                    std::vector<glm::vec4> means;
                    for (int y = 0; y < m.height; ++y) {
                        for (int x = 0; x < m.width; ++x) {
                            auto at = [&](int dx, int dy) {
                                return above_means[std::size_t(std::min(2 * y + dy, above.height - 1)) *
                                                       std::size_t(above.width) +
                                                   std::size_t(std::min(2 * x + dx, above.width - 1))];
                            };
                            const glm::vec4 mean = (((at(0, 0) + at(1, 0)) + at(0, 1)) + at(1, 1)) / 4.0f;
                            means.push_back(mean);
                            const glm::vec4 stored = serial.texel(int(level), x, y);
                            for (int c = 0; c < 4; ++c)
                                ASSERT_LE(std::abs(stored[c] - mean[c]), mip_tolerance)
                                    << bits << " " << w << "x" << h << " level " << level;
                            for (const Texture& t : parallel) ASSERT_EQ(t.texel(int(level), x, y), stored);
                        }
                    }
                    above_means = std::move(means);
                }
                const MipLevel& last = serial.levels.back();
                EXPECT_EQ(last.width * last.height, 1);
                for (const Texture& t : parallel) EXPECT_EQ(t.levels.size(), serial.levels.size());
            }
        }
    }
}

/// The lookup as the texture's documented rules give it, texel by texel through texel():
/// the reference for sample_level's storage-specialised reads.
int reference_wrap(int i, int n, Wrap wrap) {
    if (wrap == Wrap::clamp_to_edge) return std::clamp(i, 0, n - 1);
    if (wrap == Wrap::mirrored_repeat) {
        const int m = ((i % (2 * n)) + 2 * n) % (2 * n);
        return m < n ? m : 2 * n - 1 - m;
    }
    return ((i % n) + n) % n;
}

glm::vec4 reference_sample_level(const Texture& t, glm::vec2 uv, int level, Filter filter) {
    level = std::clamp(level, 0, int(t.levels.size()) - 1);
    const MipLevel& m = t.levels[std::size_t(level)];
    const float x = uv.x * float(m.width), y = uv.y * float(m.height);
    const auto fetch = [&](int ix, int iy) {
        return t.texel(level, reference_wrap(ix, m.width, t.sampler.wrap_s),
                       reference_wrap(iy, m.height, t.sampler.wrap_t));
    };
    if (filter == Filter::nearest) return fetch(int(std::floor(x)), int(std::floor(y)));
    const float fx = x - 0.5f, fy = y - 0.5f, x0 = std::floor(fx), y0 = std::floor(fy);
    const float tx = fx - x0, ty = fy - y0;
    const int ix = int(x0), iy = int(y0);
    return glm::mix(glm::mix(fetch(ix, iy), fetch(ix + 1, iy), tx),
                    glm::mix(fetch(ix, iy + 1), fetch(ix + 1, iy + 1), tx), ty);
}

TEST(Texture, SampleLevelReadsEachStorageAsTexelDoes) {
    // 8- and 16-bit codes (sRGB and data) at level 0, 16-bit mips above, every wrap mode,
    // nearest and bilinear, coordinates inside, outside and on the edges: bit for bit.
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> coordinate(-2.5f, 3.5f);
    for (int bits : {8, 16}) {
        const int w = 37, h = 22;
        std::vector<std::uint8_t> data;
        for (int i = 0; i < w * h * 4 * (bits / 8); ++i) data.push_back(std::uint8_t(rng()));
        for (bool srgb : {true, false}) {
            Texture t = Texture::from_pixels("t", w, h, data.data(), 4, bits, srgb, Sampler{});
            for (Wrap ws : {Wrap::repeat, Wrap::clamp_to_edge, Wrap::mirrored_repeat}) {
                for (Wrap wt : {Wrap::repeat, Wrap::clamp_to_edge, Wrap::mirrored_repeat}) {
                    t.sampler.wrap_s = ws, t.sampler.wrap_t = wt;
                    for (int n = 0; n < 300; ++n) {
                        glm::vec2 uv(coordinate(rng), coordinate(rng));
                        if (n % 10 == 0) uv = glm::vec2(float(n % 3) * 0.5f, 1.0f);  // edges and centres
                        for (int level = 0; level < int(t.levels.size()); ++level)
                            for (Filter f : {Filter::nearest, Filter::linear})
                                ASSERT_EQ(t.sample_level(uv, level, f), reference_sample_level(t, uv, level, f))
                                    << bits << " bits, level " << level << ", uv " << uv.x << "," << uv.y;
                    }
                }
            }
        }
    }
}

TEST(Texture, AGroupsMipsHoldTheTexelsOfChainsOfTheirOwnInTheChannelsKept) {
    // Three maps of one size (sRGB and data) built into one array of level 0's codes and
    // one of mips, texel by texel (a material's maps, MipGroup), keeping RGBA, G and B,
    // and R: against each built alone, every level's kept channels and every lookup's
    // are the same bits, the others read 1, and the three count the arrays' bytes once
    // between them.
    std::mt19937 rng(11);
    const int w = 130, h = 67;
    std::vector<Texture> alone, together;
    for (int k = 0; k < 3; ++k) {
        std::vector<std::uint8_t> rgba(std::size_t(w) * h * 4);
        for (auto& c : rgba) c = std::uint8_t(rng());
        alone.push_back(Texture::from_pixels("t", w, h, rgba.data(), 4, 8, k != 1, Sampler{}));
        together.push_back(Texture::without_mips("t", alone.back().codes, k != 1, Sampler{}));
    }
    const unsigned kept[3] = {0b0110u, 0b0001u, 0b1111u};
    build_mip_levels({&together[0], &together[1], &together[2]}, 2, {MipGroup{{2, 0, 1}, {kept[2], kept[0], kept[1]}}});
    // In the group's order: texture 2's RGBA, texture 0's G and B, texture 1's R, a pad.
    EXPECT_EQ(together[2].channel_code, (std::array<std::int8_t, 4>{0, 1, 2, 3}));
    EXPECT_EQ(together[0].channel_code, (std::array<std::int8_t, 4>{-1, 4, 5, -1}));
    EXPECT_EQ(together[1].channel_code, (std::array<std::int8_t, 4>{6, -1, -1, -1}));
    std::uint64_t bytes = 0;
    for (int k = 0; k < 3; ++k) {
        const Texture &a = alone[std::size_t(k)], &t = together[std::size_t(k)];
        EXPECT_EQ(t.texel_pitch, 8);
        EXPECT_EQ(t.mip_store, together[0].mip_store);
        EXPECT_EQ(t.codes, together[0].codes);  // level 0 too, at 8 bytes a texel
        bytes += t.memory_bytes();
        const auto masked = [&](glm::vec4 texel) {
            for (int c = 0; c < 4; ++c)
                if (!(kept[k] >> c & 1u)) texel[c] = 1.0f;
            return texel;
        };
        ASSERT_EQ(t.levels.size(), a.levels.size());
        for (int level = 0; level < int(t.levels.size()); ++level) {
            const std::vector<glm::vec4> want = a.level_texels(level), got = t.level_texels(level);
            for (std::size_t i = 0; i < want.size(); ++i) ASSERT_EQ(got[i], masked(want[i])) << k << " " << level;
        }
        for (int n = 0; n < 200; ++n) {
            const glm::vec2 uv(float(rng() % 1000) / 300.0f, float(rng() % 1000) / 700.0f);
            const glm::vec2 footprint(std::exp2(-float(rng() % 10)));
            const glm::vec4 got = t.sample(uv, footprint, footprint), want = a.sample(uv, footprint, footprint);
            for (int c = 0; c < 4; ++c)
                if (kept[k] >> c & 1u) {
                    ASSERT_EQ(got[c], want[c]) << k << " " << c;
                }
        }
    }
    EXPECT_EQ(bytes, together[0].codes->data.size() + together[0].mip_store->size() * sizeof(std::uint16_t));
    EXPECT_EQ(together[0].codes->data.size(), std::size_t(w) * h * 8);
    // A group's maps must share level 0's size.
    std::vector<Texture> mixed{Texture::without_mips("a", alone[0].codes, true, Sampler{}),
                               Texture::without_mips("b", checker(Sampler{}).codes, true, Sampler{})};
    EXPECT_THROW(build_mip_levels({&mixed[0], &mixed[1]}, 1, {MipGroup{{0, 1}, {}}}), std::logic_error);
}

}  // namespace
}  // namespace shade
