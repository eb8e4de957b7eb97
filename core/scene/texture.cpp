#include "core/scene/texture.h"

#include <algorithm>
#include <cmath>

#include "core/output/colour.h"

namespace shade {
namespace {

int wrap_index(int i, int n, Wrap wrap) {
    switch (wrap) {
        case Wrap::clamp_to_edge:
            return std::clamp(i, 0, n - 1);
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

Texture Texture::from_srgb8(std::string name, int width, int height, const std::uint8_t* rgba, Sampler sampler) {
    return from_pixels(std::move(name), width, height, rgba, 4, 8, true, sampler);
}

Texture Texture::from_pixels(std::string name, int width, int height, const std::uint8_t* data, int channels, int bits,
                             bool srgb, Sampler sampler) {
    Texture t;
    t.name = std::move(name);
    t.sampler = sampler;
    MipLevel base;
    base.width = width;
    base.height = height;
    base.texels.resize(std::size_t(width) * height);
    const bool wide = bits == 16;
    const float max_code = wide ? 65535.0f : 255.0f;
    // A table per code for 8 bits; 16-bit codes are decoded one by one.
    float decode8[256];
    for (int i = 0; i < 256; ++i) decode8[i] = srgb ? srgb_decode(float(i) / 255.0f) : float(i) / 255.0f;
    auto channel = [&](std::size_t pixel, int k) {
        const std::size_t at = pixel * std::size_t(channels) + std::size_t(k);
        const unsigned code = wide ? unsigned(data[2 * at]) | unsigned(data[2 * at + 1]) << 8 : data[at];
        return code;
    };
    auto colour = [&](unsigned code) {
        if (!wide) return decode8[code];
        const float v = float(code) / max_code;
        return srgb ? srgb_decode(v) : v;
    };
    for (std::size_t i = 0; i < base.texels.size(); ++i) {
        glm::vec4 texel(0.0f, 0.0f, 0.0f, 1.0f);
        if (channels <= 2) {  // grey (+ alpha)
            texel = glm::vec4(glm::vec3(colour(channel(i, 0))), channels == 2 ? float(channel(i, 1)) / max_code : 1.0f);
        } else {
            for (int k = 0; k < 3; ++k) texel[k] = colour(channel(i, k));
            if (channels == 4) texel.a = float(channel(i, 3)) / max_code;
        }
        base.texels[i] = texel;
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
