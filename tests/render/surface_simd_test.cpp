// The lanes' texture lookups (core/render/surface_simd.h) against Texture::sample, the
// scalar reference, on every SIMD target the CPU runs: odd and power-of-two sizes, sRGB
// colour and data (8- and 16-bit mips), every wrap mode, with and without mips, from
// magnified to the 1×1 level; and uvs no arithmetic can wrap exactly read inside the
// texture. The renders through these lookups are KernelAgreement's.
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/render/shading_simd.h"
#include "core/render/surface_simd.h"
#include "core/scene/texture.h"

namespace shade {
namespace {

Texture noise_texture(int w, int h, bool srgb, Sampler sampler, unsigned seed) {
    std::mt19937 rng(seed);
    std::vector<std::uint8_t> rgba(std::size_t(w) * std::size_t(h) * 4);
    for (auto& c : rgba) c = std::uint8_t(rng() & 0xff);
    return Texture::from_pixels("noise", w, h, rgba.data(), 4, 8, srgb, sampler);
}

struct Points {
    std::vector<float> u, v, dudx, dvdx, dudy, dvdy;
    void push(float a, float b, float c, float e, float f, float g) {
        u.push_back(a), v.push_back(b), dudx.push_back(c), dvdx.push_back(e), dudy.push_back(f), dvdy.push_back(g);
    }
    void pad() {
        while (u.size() % simd_max_lanes != 0)
            push(u.back(), v.back(), dudx.back(), dvdx.back(), dudy.back(), dvdy.back());
    }
};

/// Every lane's RGBA through sample_lookup.
std::vector<glm::vec4> sample_all(const Texture& t, const Points& p) {
    const std::size_t n = p.u.size();
    std::vector<float> out[4];
    for (auto& o : out) o.resize(n);
    float* const outs[4] = {out[0].data(), out[1].data(), out[2].data(), out[3].data()};
    sample_lookup(lookup_of(t, 0, nullptr, 0b1111u), p.u.data(), p.v.data(), p.dudx.data(), p.dvdx.data(),
                  p.dudy.data(), p.dvdy.data(), n, outs);
    std::vector<glm::vec4> texels;
    for (std::size_t i = 0; i < n; ++i) texels.emplace_back(out[0][i], out[1][i], out[2][i], out[3][i]);
    return texels;
}

TEST(SurfaceSimd, LookupsAgreeWithTextureSampleOnEveryTarget) {
    // Bilinear and trilinear lookups are continuous in uv and the level of detail, so the
    // lanes (fused multiply-adds, Highway's log2, the codes scaled after filtering) stay
    // within a few ulps of the scalar lookup, 2e-6, but for where u·w − ½ lands: fused
    // or not, it rounds by up to an ulp of u·w, and a texel step (at most 1) scales that.
    const auto tolerance = [](const Points& p, std::size_t i, int w, int h) {
        return 2e-6f + 0x1p-22f * std::max(std::abs(p.u[i]) * float(w), std::abs(p.v[i]) * float(h));
    };
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> uv(-3.0f, 3.0f), scale(-13.0f, 2.0f), sign(-1.0f, 1.0f);
    Points p;
    for (int i = 0; i < 1500; ++i) {
        const float size = std::exp2(scale(rng));  // from a 1/8192 of the texture a pixel to 4 times it
        p.push(uv(rng), uv(rng), size * sign(rng), size * sign(rng), size * sign(rng), size * sign(rng));
    }
    p.push(0.3f, 0.7f, 0.0f, 0.0f, 0.0f, 0.0f);  // no footprint: magnified
    p.pad();
    int checked = 0;
    for (std::int64_t target : simd_targets_available()) {
        use_simd_target(target);
        // 256 × 160: mip levels of 64 texels and more, whose rows are padded (mip_stride).
        for (const auto& [w, h] : {std::pair{64, 64}, std::pair{37, 23}, std::pair{1, 5}, std::pair{256, 160}}) {
            for (const bool srgb : {true, false}) {
                for (const Wrap wrap : {Wrap::repeat, Wrap::clamp_to_edge, Wrap::mirrored_repeat}) {
                    for (const bool mipmaps : {true, false}) {
                        Sampler s;
                        s.wrap_s = wrap;
                        s.wrap_t = wrap == Wrap::repeat ? Wrap::mirrored_repeat : Wrap::repeat;
                        s.mipmaps = mipmaps;
                        const Texture t = noise_texture(w, h, srgb, s, unsigned(w * 7 + h));
                        ASSERT_TRUE(lanes_sample(t));
                        const std::vector<glm::vec4> lanes = sample_all(t, p);
                        for (std::size_t i = 0; i < lanes.size(); ++i) {
                            const glm::vec4 want =
                                t.sample({p.u[i], p.v[i]}, {p.dudx[i], p.dvdx[i]}, {p.dudy[i], p.dvdy[i]});
                            for (int c = 0; c < 4; ++c) {
                                ASSERT_NEAR(lanes[i][c], want[c], tolerance(p, i, w, h))
                                    << simd_target_name(target) << " " << w << "x" << h << " srgb " << srgb << " wrap "
                                    << int(wrap) << " mips " << mipmaps << " point " << i;
                            }
                        }
                        ++checked;
                    }
                }
            }
        }
    }
    use_simd_target(0);
    EXPECT_GT(checked, 0);
}

TEST(SurfaceSimd, LookupsOfAGroupsMipArrayAgreeWithTextureSampleOnEveryTarget) {
    // Three maps' mips in one array, texel by texel (MipGroup), keeping RGB, G and B, and
    // R: each map's lanes read its own channels of every texel, and a channel not kept
    // reads 1, as Texture::sample does.
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> uv(-2.0f, 2.0f), scale(-10.0f, 0.0f);
    Points p;
    for (int i = 0; i < 600; ++i) {
        const float size = std::exp2(scale(rng));
        p.push(uv(rng), uv(rng), size, -0.5f * size, 0.25f * size, size);
    }
    p.pad();
    std::vector<Texture> maps;
    for (int k = 0; k < 3; ++k) {
        const Texture t = noise_texture(256, 160, k == 0, Sampler{}, unsigned(k + 1));
        maps.push_back(Texture::without_mips("map", t.codes, k == 0, Sampler{}));
    }
    build_mip_levels({&maps[0], &maps[1], &maps[2]}, 1, {MipGroup{{0, 1, 2}, {0b0111u, 0b0110u, 0b0001u}}});
    for (std::int64_t target : simd_targets_available()) {
        use_simd_target(target);
        for (const Texture& t : maps) {
            ASSERT_EQ(t.texel_pitch, 8);
            const std::vector<glm::vec4> lanes = sample_all(t, p);
            for (std::size_t i = 0; i < lanes.size(); ++i) {
                const glm::vec4 want = t.sample({p.u[i], p.v[i]}, {p.dudx[i], p.dvdx[i]}, {p.dudy[i], p.dvdy[i]});
                for (int c = 0; c < 4; ++c)
                    ASSERT_NEAR(lanes[i][c], want[c], 2e-6f + 0x1p-22f * 256.0f * 2.0f)
                        << simd_target_name(target) << " channel " << c << " point " << i;
            }
        }
    }
    use_simd_target(0);
}

TEST(SurfaceSimd, UvsBeyondExactArithmeticReadInsideTheTexture) {
    // NaN and ±∞ read at 0 as the scalar lookup does; uvs past 2^23 texels have no exact
    // wrap in float, and their lanes must still read some texel of the level, never memory
    // outside it (the sanitized suite checks every access).
    const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
    Points p;
    for (const float u : {nan, inf, -inf, 1e30f, -1e30f, 3e9f, -3e9f, 16777217.0f, -0.0f})
        for (const float d : {0.0f, 1e-3f, nan, inf}) p.push(u, 0.5f, d, d, d, d);
    p.pad();
    for (std::int64_t target : simd_targets_available()) {
        use_simd_target(target);
        for (const Wrap wrap : {Wrap::repeat, Wrap::clamp_to_edge, Wrap::mirrored_repeat}) {
            Sampler s;
            s.wrap_s = s.wrap_t = wrap;
            for (const int w : {64, 37}) {
                const Texture t = noise_texture(w, 16, true, s, 3);
                for (const glm::vec4& texel : sample_all(t, p)) {
                    for (int c = 0; c < 4; ++c) {
                        EXPECT_TRUE(texel[c] >= 0.0f && texel[c] <= 1.0f) << simd_target_name(target) << " " << c;
                    }
                }
                const std::vector<glm::vec4> lanes = sample_all(t, p);
                for (std::size_t i = 0; i < lanes.size(); ++i) {  // the non-finite ones as the scalar lookup
                    if (std::isfinite(p.u[i])) continue;
                    const glm::vec4 want = t.sample({p.u[i], p.v[i]}, {p.dudx[i], p.dvdx[i]}, {p.dudy[i], p.dvdy[i]});
                    for (int c = 0; c < 4; ++c) EXPECT_NEAR(lanes[i][c], want[c], 2e-6f) << i;
                }
            }
        }
    }
    use_simd_target(0);
}

}  // namespace
}  // namespace shade
