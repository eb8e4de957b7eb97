// Textures: decoded once at load (colour slots from sRGB to linear, data slots
// as stored), mip-mapped in linear values, and sampled with the glTF sampler's
// wrap and filter modes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/util/uninitialized.h"

namespace shade {

enum class Wrap { repeat, clamp_to_edge, mirrored_repeat };
enum class Filter { nearest, linear };

struct Sampler {
    Wrap wrap_s = Wrap::repeat;
    Wrap wrap_t = Wrap::repeat;
    Filter mag = Filter::linear;
    Filter min = Filter::linear;
    bool mipmaps = true;          ///< min filter is one of the *_MIPMAP_* modes
    Filter mip = Filter::linear;  ///< between mip levels
};

struct MipLevel {
    int width = 0, height = 0;
    UninitializedVector<glm::vec4> texels;  ///< linear RGBA, row 0 at the top (v = 0); written whole when built
};

struct Texture {
    std::string name;
    Sampler sampler;
    std::vector<MipLevel> levels;  ///< level 0 is the full image

    /// Builds a texture from 8-bit sRGB-encoded RGBA (alpha is linear, as glTF says).
    static Texture from_srgb8(std::string name, int width, int height, const std::uint8_t* rgba, Sampler sampler);

    /// Builds a texture from decoded image data: `channels` (1–4: grey, grey + alpha,
    /// RGB, RGBA) of 8 or 16 bits, little-endian. `srgb` decodes the colour channels
    /// from sRGB (glTF's colour slots); otherwise they are data, used as stored.
    /// Alpha is always linear.
    static Texture from_pixels(std::string name, int width, int height, const std::uint8_t* data, int channels,
                               int bits, bool srgb, Sampler sampler);

    /// Samples at uv with the screen-space derivatives of uv choosing the mip level.
    glm::vec4 sample(glm::vec2 uv, glm::vec2 duv_dx, glm::vec2 duv_dy) const;
    glm::vec4 sample_level(glm::vec2 uv, int level, Filter filter) const;
};

}  // namespace shade
