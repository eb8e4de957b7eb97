#include "core/scene/texture.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <stdexcept>

#include "core/output/colour.h"
#include "core/util/parallel.h"

namespace shade {
namespace {

/// A texel coordinate (u·width) made safe to convert to int without changing which texel
/// it wraps to: far outside (a texture transform's offset of 1e30) a repeating one is
/// reduced by whole periods and a clamped one clamped; a NaN or Inf reads texel 0.
float reduced_coordinate(float x, int n, Wrap wrap) {
    constexpr float exact = 16777216.0f;  // 2^24: up to here a float is a whole texel index exactly
    if (!std::isfinite(x)) return 0.0f;
    if (std::abs(x) < exact) return x;
    if (wrap == Wrap::clamp_to_edge) return std::clamp(x, -1.0f, float(n) + 1.0f);
    return std::fmod(x, 2.0f * float(n));  // a whole number of both wraps' periods
}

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

/// Code → linear value for 8-bit codes, colour channels decoded from sRGB or as stored.
const std::array<float, 256>& table8(bool srgb) {
    static const auto make = [](bool s) {
        std::array<float, 256> t;
        for (int i = 0; i < 256; ++i) t[std::size_t(i)] = s ? srgb_decode(float(i) / 255.0f) : float(i) / 255.0f;
        return t;
    };
    static const std::array<float, 256> linear = make(false), encoded = make(true);
    return srgb ? encoded : linear;
}

/// The same for 16-bit codes, made on first use (256 KB each).
const std::vector<float>& table16(bool srgb) {
    static std::once_flag once[2];
    static std::vector<float> tables[2];
    std::call_once(once[srgb], [&] {
        std::vector<float>& t = tables[srgb];
        t.resize(65536);
        for (int i = 0; i < 65536; ++i) {
            const float v = float(i) / 65535.0f;
            t[std::size_t(i)] = srgb ? srgb_decode(v) : v;
        }
    });
    return tables[srgb];
}

/// An 8-bit texel (level 0) as linear RGBA: channel c at code channel[c] (1 where not
/// kept), the colour channels through `colour`.
glm::vec4 code8_texel(const std::uint8_t* codes, const std::array<std::int8_t, 4>& channel, const float* colour) {
    glm::vec4 texel(1.0f);
    for (int c = 0; c < 4; ++c) {
        const int at = channel[std::size_t(c)];
        if (at >= 0) texel[c] = c < 3 ? colour[codes[at]] : float(codes[at]) / 255.0f;
    }
    return texel;
}

/// A linear value in [0, 1] to its nearest 16-bit code (in double: v · 65535 in float
/// rounds by up to 1/256 of a step, enough to pick the farther code).
std::uint16_t unorm16(float v) { return std::uint16_t(double(std::clamp(v, 0.0f, 1.0f)) * 65535.0 + 0.5); }

/// Rows [y_begin, y_end) of the level below the source (the next smaller), each texel the
/// mean of its 2×2 source texels in linear light, in float to `means` (the next level's
/// source) and as 16-bit codes to `codes`, `pitch` codes from one texel to the next,
/// channel c at code channel[c] (none where −1); `fetch(x, y)` reads a source texel.
/// The sum runs in a fixed order, so the mips are the same bits however rows are split.
template <typename Fetch>
void downsample_rows(const Fetch& fetch, int src_w, int src_h, int dst_w, int dst_stride, std::size_t pitch,
                     const std::array<std::int8_t, 4>& channel, glm::vec4* means, std::uint16_t* codes, int y_begin,
                     int y_end) {
    for (int y = y_begin; y < y_end; ++y) {
        const int y0 = std::min(2 * y, src_h - 1), y1 = std::min(2 * y + 1, src_h - 1);
        const std::size_t row = std::size_t(y) * std::size_t(dst_w);
        std::uint16_t* const out = codes + std::size_t(y) * std::size_t(dst_stride) * pitch;
        for (int x = 0; x < dst_w; ++x) {
            const int x0 = std::min(2 * x, src_w - 1), x1 = std::min(2 * x + 1, src_w - 1);
            glm::vec4 sum = fetch(x0, y0);
            sum += fetch(x1, y0);
            sum += fetch(x0, y1);
            sum += fetch(x1, y1);
            const glm::vec4 mean = sum / 4.0f;
            means[row + std::size_t(x)] = mean;
            for (int c = 0; c < 4; ++c)
                if (channel[std::size_t(c)] >= 0)
                    out[std::size_t(x) * pitch + std::size_t(channel[std::size_t(c)])] = unorm16(mean[c]);
        }
    }
}

/// Rows [y_begin, y_end) of level `level + 1` from level `level`: level 0 read through the
/// codes' table, the others from the float means kept while the mips are built (one
/// branch a row band, none a texel).
void downsample(Texture& t, int level, const glm::vec4* source_means, glm::vec4* means, int y_begin, int y_end,
                const std::array<float, 256>& colour8, const std::vector<float>* colour16) {
    const MipLevel& src = t.levels[std::size_t(level)];
    const MipLevel& dst = t.levels[std::size_t(level) + 1];
    // The float means are packed rows; level 0's codes are rows `stride` apart.
    const std::size_t row = std::size_t(src.width), codes_row = std::size_t(src.stride);
    const std::size_t pitch = std::size_t(t.texel_pitch);
    std::uint16_t* const codes = t.mip_store->data() + dst.offset * pitch;
    if (level > 0) {
        downsample_rows([&](int x, int y) { return source_means[std::size_t(y) * row + std::size_t(x)]; }, src.width,
                        src.height, dst.width, dst.stride, pitch, t.channel_code, means, codes, y_begin, y_end);
    } else if (t.codes->bits == 16) {
        const std::uint8_t* p = t.codes->data.data();
        const std::vector<float>& colour = *colour16;
        downsample_rows(
            [&](int x, int y) {
                const std::uint8_t* c = p + (std::size_t(y) * codes_row + std::size_t(x)) * 8;
                auto code = [&](int k) { return unsigned(c[2 * k]) | unsigned(c[2 * k + 1]) << 8; };
                return glm::vec4(colour[code(0)], colour[code(1)], colour[code(2)], float(code(3)) / 65535.0f);
            },
            src.width, src.height, dst.width, dst.stride, pitch, t.channel_code, means, codes, y_begin, y_end);
    } else {
        const std::uint8_t* p = t.codes->data.data();
        downsample_rows(
            [&](int x, int y) {
                return code8_texel(p + (std::size_t(y) * codes_row + std::size_t(x)) * pitch, t.channel_code,
                                   colour8.data());
            },
            src.width, src.height, dst.width, dst.stride, pitch, t.channel_code, means, codes, y_begin, y_end);
    }
}

/// A 16-bit mip texel as linear RGBA, channel c at code channel[c] (1 where not kept).
glm::vec4 mip_texel(const std::uint16_t* codes, const std::array<std::int8_t, 4>& channel) {
    glm::vec4 texel(1.0f);
    for (int c = 0; c < 4; ++c)
        if (channel[std::size_t(c)] >= 0) texel[c] = float(codes[channel[std::size_t(c)]]) / 65535.0f;
    return texel;
}

}  // namespace

Texture Texture::from_srgb8(std::string name, int width, int height, const std::uint8_t* rgba, Sampler sampler) {
    return from_pixels(std::move(name), width, height, rgba, 4, 8, true, sampler);
}

Texture Texture::from_pixels(std::string name, int width, int height, const std::uint8_t* data, int channels, int bits,
                             bool srgb, Sampler sampler) {
    auto codes = std::make_shared<TextureCodes>();
    codes->width = width;
    codes->height = height;
    codes->bits = bits;
    const int bytes = bits / 8;
    const std::size_t texels = std::size_t(width) * std::size_t(height);
    codes->data.resize(texels * 4 * std::size_t(bytes));
    const unsigned top = bits == 16 ? 65535u : 255u;
    // Where each of R, G, B, A comes from: grey fills R, G and B; a missing alpha is opaque (-1).
    const int source[4] = {channels <= 2 ? 0 : 0, channels <= 2 ? 0 : 1, channels <= 2 ? 0 : 2,
                           channels == 2   ? 1
                           : channels == 4 ? 3
                                           : -1};
    for (std::size_t i = 0; i < texels; ++i) {
        for (int k = 0; k < 4; ++k) {
            unsigned code = top;
            if (source[k] >= 0) {
                const std::size_t at = i * std::size_t(channels) + std::size_t(source[k]);
                code = bytes == 2 ? unsigned(data[2 * at]) | unsigned(data[2 * at + 1]) << 8 : data[at];
            }
            const std::size_t out = (i * 4 + std::size_t(k)) * std::size_t(bytes);
            codes->data[out] = std::uint8_t(code & 0xffu);
            if (bytes == 2) codes->data[out + 1] = std::uint8_t(code >> 8);
        }
    }
    return from_codes(std::move(name), std::move(codes), srgb, sampler);
}

Texture Texture::without_mips(std::string name, std::shared_ptr<const TextureCodes> codes, bool srgb, Sampler sampler) {
    Texture t;
    t.name = std::move(name);
    t.sampler = sampler;
    t.srgb_ = srgb;
    MipLevel base;
    base.width = codes->width;
    base.height = codes->height;
    base.stride = codes->width;
    t.codes = std::move(codes);
    t.levels.push_back(std::move(base));
    return t;
}

Texture Texture::from_codes(std::string name, std::shared_ptr<const TextureCodes> codes, bool srgb, Sampler sampler) {
    Texture t = without_mips(std::move(name), std::move(codes), srgb, sampler);
    build_mip_levels({&t}, 1);
    return t;
}

namespace {

/// `means` and `next` (one each a texture of the batch) are kept from batch to batch,
/// so that every batch writes into the same pages.
using MeanBuffers = std::vector<UninitializedVector<glm::vec4>>;

void build_mip_batch(const std::vector<Texture*>& textures, int threads, MeanBuffers& means, MeanBuffers& next) {
    // Level by level, every texture's rows in bands of about 64 KB of output, so that
    // one large image keeps every thread busy; level n + 1 waits for level n, whose
    // float means are kept until then (each stored level is quantised from floats, so
    // its error is its own half step, not the sum of the levels above).
    constexpr std::size_t band_texels = 4096;
    if (means.size() < textures.size()) means.resize(textures.size()), next.resize(textures.size());
    for (std::size_t level = 0;; ++level) {
        struct Band {
            std::size_t texture;
            int y_begin, y_end;
        };
        std::vector<Band> bands;
        for (std::size_t i = 0; i < textures.size(); ++i) {
            Texture* t = textures[i];
            if (t->levels.size() != level + 1) continue;
            const MipLevel& src = t->levels.back();
            if (src.width == 1 && src.height == 1) continue;
            MipLevel dst;
            dst.width = std::max(1, src.width / 2);
            dst.height = std::max(1, src.height / 2);
            dst.stride = mip_stride(dst.width);
            const std::size_t texels = std::size_t(dst.width) * std::size_t(dst.height);
            // Level 1 starts the chain (its array made by build_mip_levels).
            if (level > 0) dst.offset = src.offset + std::size_t(src.stride) * std::size_t(src.height);
            next[i].resize(texels);
            const int rows = int(std::max<std::size_t>(1, band_texels / std::size_t(dst.width)));
            for (int y = 0; y < dst.height; y += rows) bands.push_back({i, y, std::min(dst.height, y + rows)});
            t->levels.push_back(std::move(dst));
        }
        if (bands.empty()) return;
        parallel_for(bands.size(), threads, [&](std::size_t k) {
            const Band& b = bands[k];
            Texture& t = *textures[b.texture];
            const bool wide = level == 0 && t.codes->bits == 16;
            downsample(t, int(level), means[b.texture].data(), next[b.texture].data(), b.y_begin, b.y_end,
                       table8(t.srgb()), wide ? &table16(t.srgb()) : nullptr);
        });
        for (std::size_t i = 0; i < textures.size(); ++i) std::swap(means[i], next[i]);
    }
}

/// The texels of the chain below a w × h level 0, its rows' padding included.
std::size_t chain_texels(int width, int height) {
    std::size_t total = 0;
    if (width == 1 && height == 1) return 0;
    for (int w = std::max(1, width / 2), h = std::max(1, height / 2);; w = std::max(1, w / 2), h = std::max(1, h / 2)) {
        total += std::size_t(mip_stride(w)) * std::size_t(h);
        if (w == 1 && h == 1) break;
    }
    return total;
}

/// A group's members' level-0 codes copied into one array, their kept channels side by
/// side (`layout`, `pitch` bytes a texel; the padding zero), in row bands on `threads`.
std::shared_ptr<const TextureCodes> group_codes(const std::vector<const TextureCodes*>& members,
                                                const std::vector<std::array<std::int8_t, 4>>& layout, int pitch,
                                                int threads) {
    auto group = std::make_shared<TextureCodes>();
    group->width = members[0]->width, group->height = members[0]->height, group->bits = 8;
    const std::size_t width = std::size_t(group->width), step = std::size_t(pitch);
    group->data.resize(width * std::size_t(group->height) * step);
    // Each member's kept channels as (source byte, destination byte) pairs, and the padding.
    struct Move {
        std::size_t from, to;
    };
    std::vector<std::vector<Move>> moves(members.size());
    std::vector<std::size_t> padding(step, 1);
    for (std::size_t k = 0; k < members.size(); ++k) {
        for (std::size_t c = 0; c < 4; ++c) {
            if (layout[k][c] < 0) continue;
            moves[k].push_back({c, std::size_t(layout[k][c])});
            padding[std::size_t(layout[k][c])] = 0;
        }
    }
    constexpr std::size_t band = 64;
    parallel_for((std::size_t(group->height) + band - 1) / band, threads, [&](std::size_t b) {
        const std::size_t y0 = b * band, y1 = std::min<std::size_t>(std::size_t(group->height), y0 + band);
        const std::size_t texels = (y1 - y0) * width;
        std::uint8_t* const out = group->data.data() + y0 * width * step;
        for (std::size_t at = 0; at < step; ++at)
            if (padding[at])
                for (std::size_t i = 0; i < texels; ++i) out[i * step + at] = 0;
        for (std::size_t k = 0; k < members.size(); ++k) {
            const std::uint8_t* const in = members[k]->data.data() + y0 * width * 4;
            for (const Move& m : moves[k]) {  // a channel at a time: a loop of one stride each side
                const std::uint8_t* from = in + m.from;
                std::uint8_t* to = out + m.to;
                for (std::size_t i = 0; i < texels; ++i) to[i * step] = from[i * 4];
            }
        }
    });
    return group;
}

}  // namespace

void build_mip_levels(const std::vector<Texture*>& textures, int threads, const std::vector<MipGroup>& groups) {
    // Every chain's array at once (written as its levels are built): one per group,
    // its members' kept channels side by side, or RGBA in one of its own. A group's
    // level 0 is packed the same way first, and the images' own codes freed once the
    // mips' array is made. Measured on DamagedHelmet (peak RSS): packed after the mips
    // (which would then read each image's contiguous codes, 16 ms less), 37 MB more;
    // the images' codes freed before the mips' array is allocated, 30 MB more.
    std::vector<bool> placed(textures.size(), false);
    const auto store_for = [&](const std::vector<std::size_t>& members, const std::vector<unsigned>& channels) {
        const MipLevel& base = textures[members[0]]->levels[0];
        std::vector<std::array<std::int8_t, 4>> layout(members.size());
        int codes = 0;
        for (std::size_t k = 0; k < members.size(); ++k) {
            const unsigned kept = k < channels.size() ? channels[k] : 0b1111u;
            for (int c = 0; c < 4; ++c) layout[k][std::size_t(c)] = std::int8_t(kept >> c & 1u ? codes++ : -1);
        }
        const int pitch = (codes + 3) / 4 * 4;
        std::shared_ptr<const TextureCodes> level0;
        if (members.size() > 1) {
            std::vector<const TextureCodes*> own;
            for (std::size_t k : members) {
                const Texture& t = *textures[k];
                if (t.levels[0].width != base.width || t.levels[0].height != base.height || !t.codes ||
                    t.codes->bits != 8)
                    throw std::logic_error("build_mip_levels: a group's textures differ in size or are not 8-bit");
                own.push_back(t.codes.get());
            }
            level0 = group_codes(own, layout, pitch, threads);
        }
        const std::size_t texels = chain_texels(base.width, base.height);
        auto store =
            texels ? std::make_shared<UninitializedVector<std::uint16_t>>(texels * std::size_t(pitch)) : nullptr;
        for (std::size_t k = 0; k < members.size(); ++k) {
            Texture& t = *textures[members[k]];
            int own = 0;
            for (const std::int8_t c : layout[k]) own += c >= 0;
            if (level0) t.codes = level0;  // the images' own are freed
            t.mip_store = store, t.texel_pitch = pitch, t.channel_code = layout[k];
            t.codes_owned = own + (k == 0 ? pitch - codes : 0);  // the first holds the padding
            placed[members[k]] = true;
        }
    };
    for (const MipGroup& group : groups) store_for(group.members, group.channels);
    for (std::size_t i = 0; i < textures.size(); ++i)
        if (!placed[i]) store_for({i}, {});
    // In batches whose float means (a quarter of level 0's texels at 16 bytes, and the
    // level below while it is made) stay under 32 MB: five 2048² maps at once held
    // 100 MB of them at the peak, more than their whole mip chains.
    constexpr std::size_t budget = std::size_t(32) << 20;
    std::vector<Texture*> batch;
    std::size_t held = 0;
    MeanBuffers means, next;
    for (Texture* t : textures) {
        const std::size_t bytes = std::size_t(t->levels[0].width) * std::size_t(t->levels[0].height) / 4 * 20;
        if (!batch.empty() && held + bytes > budget) {
            build_mip_batch(batch, threads, means, next);
            batch.clear(), held = 0;
        }
        batch.push_back(t), held += bytes;
    }
    if (!batch.empty()) build_mip_batch(batch, threads, means, next);
}

const float* Texture::code_table8() const { return table8(srgb_).data(); }

glm::vec4 Texture::code_texel(std::size_t index) const {
    const std::uint8_t* p = codes->data.data();
    if (codes->bits == 16) {
        const std::vector<float>& colour = table16(srgb_);
        auto code = [&](int k) {
            const std::size_t at = (index * 4 + std::size_t(k)) * 2;
            return unsigned(p[at]) | unsigned(p[at + 1]) << 8;
        };
        return {colour[code(0)], colour[code(1)], colour[code(2)], float(code(3)) / 65535.0f};
    }
    return code8_texel(p + index * std::size_t(texel_pitch), channel_code, table8(srgb_).data());
}

glm::vec4 Texture::texel(int level, int x, int y) const {
    const MipLevel& m = levels[std::size_t(level)];
    const std::size_t index = std::size_t(y) * std::size_t(m.stride) + std::size_t(x);
    return level == 0 && codes ? code_texel(index)
                               : mip_texel(mip_texels(level) + index * std::size_t(texel_pitch), channel_code);
}

std::vector<glm::vec4> Texture::level_texels(int level) const {
    const MipLevel& m = levels[std::size_t(level)];
    std::vector<glm::vec4> out;
    out.reserve(std::size_t(m.width) * std::size_t(m.height));
    for (int y = 0; y < m.height; ++y)
        for (int x = 0; x < m.width; ++x) out.push_back(texel(level, x, y));
    return out;
}

std::uint64_t Texture::memory_bytes() const {
    // Its share of arrays a group shares (codes_owned of each texel's texel_pitch).
    std::uint64_t bytes = codes ? codes->data.size() / std::size_t(texel_pitch) * std::size_t(codes_owned) : 0;
    if (mip_store)
        bytes += mip_store->size() / std::size_t(texel_pitch) * std::size_t(codes_owned) * sizeof(std::uint16_t);
    return bytes;
}

std::uint64_t texture_bytes(int width, int height, int bits) {
    const std::uint64_t texels = std::uint64_t(width) * std::uint64_t(height);
    // The codes, then the mips (at most 16 bits) and their rows' padding (mip_stride).
    return texels * 4 * std::uint64_t(bits / 8) + texels * 8 / 3 + std::uint64_t(height) * 2 * 64;
}

namespace {

/// One level's nearest or bilinear lookup; `read(index)` gives texel `index` of the level
/// as linear RGBA, from the storage it has (codes through a table, or floats), so that
/// no fetch tests which. The four texels' wrapped columns and rows are found once.
template <typename Read>
glm::vec4 filter_level(const MipLevel& m, const Sampler& sampler, glm::vec2 uv, Filter filter, const Read& read) {
    const float x = reduced_coordinate(uv.x * float(m.width), m.width, sampler.wrap_s);
    const float y = reduced_coordinate(uv.y * float(m.height), m.height, sampler.wrap_t);
    const auto at = [&](int ix, int iy) { return std::size_t(iy) * std::size_t(m.stride) + std::size_t(ix); };
    if (filter == Filter::nearest) {
        return read(at(wrap_index(int(std::floor(x)), m.width, sampler.wrap_s),
                       wrap_index(int(std::floor(y)), m.height, sampler.wrap_t)));
    }
    const float fx = x - 0.5f, fy = y - 0.5f;
    const float x0 = std::floor(fx), y0 = std::floor(fy);
    const float tx = fx - x0, ty = fy - y0;
    const int ix = int(x0), iy = int(y0);
    const int xa = wrap_index(ix, m.width, sampler.wrap_s), xb = wrap_index(ix + 1, m.width, sampler.wrap_s);
    const int ya = wrap_index(iy, m.height, sampler.wrap_t), yb = wrap_index(iy + 1, m.height, sampler.wrap_t);
    const glm::vec4 top = glm::mix(read(at(xa, ya)), read(at(xb, ya)), tx);
    const glm::vec4 bottom = glm::mix(read(at(xa, yb)), read(at(xb, yb)), tx);
    return glm::mix(top, bottom, ty);
}

}  // namespace

glm::vec4 Texture::sample_level(glm::vec2 uv, int level, Filter filter) const {
    level = std::clamp(level, 0, int(levels.size()) - 1);
    const MipLevel& m = levels[std::size_t(level)];
    if (level > 0 || !codes) {
        const std::uint16_t* texels = mip_texels(level);
        const std::size_t pitch = std::size_t(texel_pitch);
        const std::array<std::int8_t, 4> channel = channel_code;
        return filter_level(m, sampler, uv, filter,
                            [texels, pitch, channel](std::size_t i) { return mip_texel(texels + i * pitch, channel); });
    }
    // Level 0: the image's codes, as code_texel reads them.
    const std::uint8_t* p = codes->data.data();
    if (codes->bits == 16) {
        const float* colour = table16(srgb_).data();
        return filter_level(m, sampler, uv, filter, [p, colour](std::size_t i) {
            const std::uint8_t* c = p + i * 8;
            const auto code = [c](int k) { return unsigned(c[2 * k]) | unsigned(c[2 * k + 1]) << 8; };
            return glm::vec4(colour[code(0)], colour[code(1)], colour[code(2)], float(code(3)) / 65535.0f);
        });
    }
    const float* colour = table8(srgb_).data();
    const std::size_t pitch = std::size_t(texel_pitch);
    const std::array<std::int8_t, 4> channel = channel_code;
    return filter_level(m, sampler, uv, filter, [p, colour, pitch, channel](std::size_t i) {
        return code8_texel(p + i * pitch, channel, colour);
    });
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
