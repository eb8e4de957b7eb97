#include "core/texture.h"

#include <algorithm>
#include <cmath>

#include "core/colour.h"

namespace shade {
namespace {

int wrap_index(int i, int n, Wrap wrap) {
    switch (wrap) {
        case Wrap::clamp_to_edge: return std::clamp(i, 0, n - 1);
        case Wrap::mirrored_repeat: {
            const int period = 2 * n;
            int m = i % period;
            if (m < 0) m += period;
            return m < n ? m : period - 1 - m;
        }
        case Wrap::repeat:
        default: {
            int m = i % n;
            return m < 0 ? m + n : m;
        }
    }
}

MipLevel downsample(const MipLevel& src) {
    MipLevel dst;
    dst.width = std::max(1, src.width / 2);
    dst.height = std::max(1, src.height / 2);
    dst.texels.resize(std::size_t(dst.width) * dst.height);
    for (int y = 0; y < dst.height; ++y) {
        for (int x = 0; x < dst.width; ++x) {
            glm::vec4 sum(0.0f);
            int count = 0;
            for (int dy = 0; dy < 2; ++dy) {
                for (int dx = 0; dx < 2; ++dx) {
                    const int sx = std::min(2 * x + dx, src.width - 1);
                    const int sy = std::min(2 * y + dy, src.height - 1);
                    sum += src.texels[std::size_t(sy) * src.width + sx];
                    ++count;
                }
            }
            dst.texels[std::size_t(y) * dst.width + x] = sum / float(count);
        }
    }
    return dst;
}

}  // namespace

Texture Texture::from_srgb8(std::string name, int width, int height, const std::uint8_t* rgba,
                            Sampler sampler) {
    Texture t;
    t.name = std::move(name);
    t.sampler = sampler;
    MipLevel base;
    base.width = width;
    base.height = height;
    base.texels.resize(std::size_t(width) * height);
    float decode[256];
    for (int i = 0; i < 256; ++i) decode[i] = srgb_decode(float(i) / 255.0f);
    for (std::size_t i = 0; i < base.texels.size(); ++i) {
        const std::uint8_t* p = rgba + 4 * i;
        base.texels[i] = glm::vec4(decode[p[0]], decode[p[1]], decode[p[2]], float(p[3]) / 255.0f);
    }
    t.levels.push_back(std::move(base));
    // Mip levels are averaged in linear light, where averaging is physically right.
    while (t.levels.back().width > 1 || t.levels.back().height > 1) {
        t.levels.push_back(downsample(t.levels.back()));
    }
    return t;
}

glm::vec4 Texture::sample_level(glm::vec2 uv, int level, Filter filter) const {
    const MipLevel& m = levels[std::size_t(std::clamp(level, 0, int(levels.size()) - 1))];
    const float x = uv.x * float(m.width);
    const float y = uv.y * float(m.height);
    auto texel = [&](int ix, int iy) {
        return m.texels[std::size_t(wrap_index(iy, m.height, sampler.wrap_t)) * m.width +
                        wrap_index(ix, m.width, sampler.wrap_s)];
    };
    if (filter == Filter::nearest) {
        return texel(int(std::floor(x)), int(std::floor(y)));
    }
    const float fx = x - 0.5f, fy = y - 0.5f;
    const float x0 = std::floor(fx), y0 = std::floor(fy);
    const float tx = fx - x0, ty = fy - y0;
    const int ix = int(x0), iy = int(y0);
    const glm::vec4 top = glm::mix(texel(ix, iy), texel(ix + 1, iy), tx);
    const glm::vec4 bottom = glm::mix(texel(ix, iy + 1), texel(ix + 1, iy + 1), tx);
    return glm::mix(top, bottom, ty);
}

glm::vec4 Texture::sample(glm::vec2 uv, glm::vec2 duv_dx, glm::vec2 duv_dy) const {
    if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) uv = glm::vec2(0.0f);
    const glm::vec2 size(float(levels[0].width), float(levels[0].height));
    const float rho = std::max(glm::length(duv_dx * size), glm::length(duv_dy * size));
    const float lod = rho > 0.0f && std::isfinite(rho) ? std::log2(rho) : 0.0f;
    if (lod <= 0.0f || !sampler.mipmaps) {
        return sample_level(uv, 0, lod <= 0.0f ? sampler.mag : sampler.min);
    }
    const float max_level = float(levels.size() - 1);
    const float clamped = std::min(lod, max_level);
    if (sampler.mip == Filter::nearest) {
        return sample_level(uv, int(std::lround(clamped)), sampler.min);
    }
    const int lo = int(std::floor(clamped));
    const float t = clamped - float(lo);
    const glm::vec4 a = sample_level(uv, lo, sampler.min);
    if (t == 0.0f) return a;
    return glm::mix(a, sample_level(uv, lo + 1, sampler.min), t);
}

}  // namespace shade
