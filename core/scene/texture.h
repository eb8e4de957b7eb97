// Textures: decoded once at load and sampled with the glTF sampler's wrap and filter
// modes. The full-size level keeps the image's own codes (RGBA, 8 or 16 bits) and turns
// a texel into linear values as it is read, through a table (colour slots from sRGB,
// data slots as stored): 4 bytes a texel instead of 16, and the same floats a decode to
// float would give. The mip levels are averaged in linear light, in float, and kept as
// 16-bit linear codes: 8 bytes a texel instead of 16, each within half a step (2⁻¹⁷) of
// its float mean (mip_tolerance), so that a minified lookup reads half the memory. A
// material's maps read at the same places share both arrays, keeping only the channels
// read (MipGroup).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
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

/// How far a mip texel's value is from the float mean it was averaged to: half a step of
/// its 16-bit code, and the rounding of code / 65535 to float (tests/scene/texture_test.cpp).
/// (8-bit mips for the data maps would read a quarter of today's memory, not a half: on
/// DamagedHelmet under the glTF BRDF their half step of roughness moved a near-mirror
/// highlight from 2.50 to 3.31.)
inline constexpr float mip_tolerance = 0.5f / 65535.0f + 0x1p-24f;

struct MipLevel {
    int width = 0, height = 0;
    /// Where the level's texels start in Texture::mips, in texels (level 0's are the
    /// image's codes, Texture::codes, instead).
    std::size_t offset = 0;
    /// Texels from one row's start to the next's: the width at level 0 (the image's
    /// codes), mip_stride(width) above it.
    int stride = 0;
};

/// A mip level's row stride: a cache line (8 texels) past its width, from 64 texels up.
/// Rows of a power-of-two width are a multiple of 4 KiB apart, so a column's texels
/// all fell in one of the caches' sets, and a footprint that runs down a map (a uv
/// island turned on the screen) evicted its own lines; a line more a row moves each row
/// to the next set.
inline int mip_stride(int width) { return width >= 64 ? width + 8 : width; }

/// An image's decoded codes, shared by the textures that read it (its sRGB and its linear
/// use, other samplers): RGBA, `bits` 8 or 16 (little-endian), row 0 at the top. Or a
/// MipGroup's maps' 8-bit codes side by side (Texture::texel_pitch, channel_code).
struct TextureCodes {
    int width = 0, height = 0, bits = 8;
    UninitializedVector<std::uint8_t> data;  ///< written whole by the decoder; on huge pages when large
};

struct MipGroup;

struct Texture {
    std::string name;
    Sampler sampler;
    std::vector<MipLevel> levels;               ///< level 0 is the full image
    std::shared_ptr<const TextureCodes> codes;  ///< level 0's texels
    /// Levels 1… one after another: linear 16-bit codes (value = code / 65535), rows from
    /// the top (v = 0) MipLevel::stride apart; written whole when built but for the rows'
    /// padding, which nothing reads. One array, so that a lane of SIMD code reads its own
    /// level from one base.
    std::shared_ptr<UninitializedVector<std::uint16_t>> mip_store;
    /// Every level's texel: `texel_pitch` codes (level 0's of `codes->bits`, the mips' of
    /// 16), channel c at code channel_code[c]. RGBA alone; or a MipGroup's (a material's
    /// maps read at the same places) side by side in both arrays, texel by texel, so that
    /// one lookup of the maps shares its cache lines, keeping only the channels some
    /// reader needs (MipGroup::channels): one not kept (channel_code −1) reads as 1.
    int texel_pitch = 4;
    std::array<std::int8_t, 4> channel_code{0, 1, 2, 3};
    int codes_owned = 4;  ///< of each texel's codes, those counted as this texture's

    /// Level `level` ≥ 1's first texel (texel i is i · texel_pitch codes on).
    const std::uint16_t* mip_texels(int level) const {
        return mip_store->data() + levels[std::size_t(level)].offset * std::size_t(texel_pitch);
    }

    /// Builds a texture from 8-bit sRGB-encoded RGBA (alpha is linear, as glTF says).
    static Texture from_srgb8(std::string name, int width, int height, const std::uint8_t* rgba, Sampler sampler);

    /// Builds a texture from decoded image data: `channels` (1–4: grey, grey + alpha,
    /// RGB, RGBA) of 8 or 16 bits, little-endian. `srgb` decodes the colour channels
    /// from sRGB (glTF's colour slots); otherwise they are data, used as stored.
    /// Alpha is always linear.
    static Texture from_pixels(std::string name, int width, int height, const std::uint8_t* data, int channels,
                               int bits, bool srgb, Sampler sampler);
    /// The same from codes already RGBA, kept as they are (no copy).
    static Texture from_codes(std::string name, std::shared_ptr<const TextureCodes> codes, bool srgb, Sampler sampler);
    /// Level 0 alone, for build_mip_levels to complete with others in parallel.
    static Texture without_mips(std::string name, std::shared_ptr<const TextureCodes> codes, bool srgb,
                                Sampler sampler);

    /// Samples at uv with the screen-space derivatives of uv choosing the mip level.
    glm::vec4 sample(glm::vec2 uv, glm::vec2 duv_dx, glm::vec2 duv_dy) const;
    glm::vec4 sample_level(glm::vec2 uv, int level, Filter filter) const;

    /// Texel (x, y) of a level, linear RGBA.
    glm::vec4 texel(int level, int x, int y) const;
    /// A level's texels, linear RGBA, row by row (for uploads and tests).
    std::vector<glm::vec4> level_texels(int level) const;
    /// The bytes it holds: level 0's codes (shared ones counted whole) and the mips.
    std::uint64_t memory_bytes() const;
    /// Whether level 0's colour codes are sRGB-encoded (a colour slot's) or data.
    bool srgb() const { return srgb_; }
    /// The linear values of 8-bit colour codes at level 0 (256: sRGB-decoded, or code / 255).
    const float* code_table8() const;

private:
    friend void build_mip_levels(const std::vector<Texture*>& textures, int threads,
                                 const std::vector<MipGroup>& groups);
    bool srgb_ = false;
    glm::vec4 code_texel(std::size_t index) const;
};

/// Textures whose mips share one array, texel by texel (Texture::mip_store).
struct MipGroup {
    std::vector<std::size_t> members;  ///< indices into build_mip_levels' textures, of one level-0 size
    std::vector<unsigned> channels;    ///< each member's channels its readers need (bit c: RGBA)
};

/// Mip levels down to 1×1 for textures holding level 0 alone, averaged in linear light
/// (where averaging is physically right), spread over `threads` threads; the same bits
/// for any thread count. Each of `groups` (8-bit codes) shares one array of level 0's
/// codes, copied from theirs, and one of mips: its members' kept channels side by side
/// in each texel, padded to a multiple of four codes (the lanes read a texel in 32- and
/// 64-bit words); the textures in no group keep RGBA in arrays of their own.
void build_mip_levels(const std::vector<Texture*>& textures, int threads, const std::vector<MipGroup>& groups = {});

/// The bytes a texture of width × height of `bits`-bit codes will hold, mips included.
std::uint64_t texture_bytes(int width, int height, int bits);

}  // namespace shade
