#include "core/output/image_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/output/exr_file.h"
#include "core/output/oiio_bridge.h"
#include "core/output/png_file.h"
#include "core/util/error.h"
#include "core/util/parallel.h"
#include "core/util/uninitialized.h"

namespace shade {
namespace {

std::string lowercase(std::string text) {
    std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return text;
}

bool is_png(const std::filesystem::path& path) { return lowercase(path.extension().string()) == ".png"; }
bool is_exr(const std::filesystem::path& path) { return lowercase(path.extension().string()) == ".exr"; }

}  // namespace

PendingFile write_exr(const std::filesystem::path& path, const Image& image, const std::vector<ExrLayer>& layers,
                      const std::map<std::string, std::string>& metadata, const ExrOptions& options,
                      ExrReport* report) {
    const std::size_t pixels = std::size_t(image.width) * std::size_t(image.height);
    std::vector<ExrChannel> channels;
    const float* rgba = &image.pixels[0][0];
    for (int c = 0; c < 4; ++c) channels.push_back({std::string(1, "RGBA"[c]), rgba + c, 4});
    for (const ExrLayer& l : layers) {
        for (std::size_t c = 0; c < l.channels.size(); ++c)
            channels.push_back({l.name + "." + l.channels[c], l.values.data() + c, l.channels.size()});
    }
    // Half holds at most 65504: finite values beyond it are clamped rather than let
    // the conversion turn them into inf, and counted. Only then is a copy made.
    std::vector<std::vector<float>> clamped_copies;
    if (options.half) {
        constexpr float half_max = 65504.0f;
        std::size_t clamped = 0;
        for (ExrChannel& c : channels) {
            std::vector<float>& copy = clamped_copies.emplace_back(pixels);
            for (std::size_t i = 0; i < pixels; ++i) {
                float v = c.base[i * c.stride];
                if (std::isfinite(v) && std::abs(v) > half_max) {
                    v = std::copysign(half_max, v);
                    ++clamped;
                }
                copy[i] = v;
            }
            c.base = copy.data();
            c.stride = 1;
        }
        if (report) report->clamped_to_half = clamped;
    }
    // OpenImageIO wrote an empty capDate (from the empty DateTime that kept the write
    // time out of the file); kept, so a file's bytes are what they were.
    std::map<std::string, std::string> attributes = metadata;
    attributes.emplace("capDate", "");
    const EncodedFile bytes = encode_exr(path.string(), image.width, image.height, channels, attributes,
                                         {options.half, options.compression, options.threads});
    return PendingFile(path, std::string_view(bytes.data(), bytes.size()));
}

bool is_jpeg(const std::filesystem::path& path) {
    const std::string ext = path.extension().string();
    return ext == ".jpg" || ext == ".jpeg" || ext == ".JPG" || ext == ".JPEG";
}

void check_display_size(const std::filesystem::path& path, int width, int height) {
    constexpr int jpeg_max_side = 65500;
    if (is_jpeg(path) && (width > jpeg_max_side || height > jpeg_max_side)) {
        throw InputError("arguments", path.string() + ": JPEG holds at most " + std::to_string(jpeg_max_side) +
                                          " pixels on a side, not " + std::to_string(width) + "×" +
                                          std::to_string(height) + "; use .png or .tif");
    }
}

UninitializedVector<std::uint16_t> display_codes(const Image& image, const DisplayPipeline& pipeline, int channels,
                                                 int bits, const DisplayOptions& options) {
    const std::size_t width = std::size_t(image.width);
    UninitializedVector<std::uint16_t> q(width * std::size_t(image.height) *
                                         std::size_t(channels));  // written whole below
    // Bands of rows on every thread, each through the whole chain (straight colour,
    // display transform, quantisation) while it is in cache: each value depends on
    // its pixel alone, so the codes are those of one pass over the image.
    constexpr std::size_t band_rows = 16;
    const std::size_t bands = (std::size_t(image.height) + band_rows - 1) / band_rows;
    parallel_for(bands, options.threads, [&](std::size_t band) {
        const std::size_t y0 = band * band_rows, y1 = std::min(y0 + band_rows, std::size_t(image.height));
        const std::size_t pixels = (y1 - y0) * width, first = y0 * width;
        std::vector<float> rgb(pixels * 3), alpha(pixels), codes(pixels * std::size_t(channels));
        for (std::size_t i = 0; i < pixels; ++i) {
            const glm::vec4& p = image.pixels[first + i];
            const float a = std::isnan(p.a) ? 0.0f : std::clamp(p.a, 0.0f, 1.0f);
            // Display files hold straight (unassociated) colour.
            const float inv = a > 0.0f ? 1.0f / a : 0.0f;
            for (int c = 0; c < 3; ++c) rgb[3 * i + std::size_t(c)] = a > 0.0f ? p[c] * inv : 0.0f;
            alpha[i] = a;
        }
        pipeline.apply(rgb.data(), pixels);
        for (std::size_t i = 0; i < pixels; ++i) {
            float* out = &codes[i * std::size_t(channels)];
            for (int c = 0; c < 3; ++c) out[c] = rgb[3 * i + std::size_t(c)];
            if (channels == 4) out[3] = alpha[i];
        }
        quantise_range(codes.data(), first * std::size_t(channels), codes.size(), image.width, channels, bits,
                       options.dither, 3, q.data() + first * std::size_t(channels));
    });
    return q;
}

PendingFile write_display(const std::filesystem::path& path, const Image& image, const DisplayPipeline& pipeline,
                          const DisplayOptions& options, const std::map<std::string, std::string>& metadata) {
    check_display_size(path, image.width, image.height);
    const bool jpeg = is_jpeg(path);
    const int bits = jpeg ? 8 : options.bits;
    const int channels = jpeg ? 3 : 4;  // JPEG has no alpha
    const UninitializedVector<std::uint16_t> q = display_codes(image, pipeline, channels, bits, options);
    const bool gamma = pipeline.settings().transform.kind == TransformKind::gamma;
    const float display_gamma = gamma ? float(pipeline.settings().transform.model.gamma) : 0.0f;
    if (is_png(path)) {
        // sRGB's chunks where OpenImageIO wrote them: a colour space named sRGB, any case.
        const PngTags tags{pipeline.output_colorspace(), lowercase(pipeline.output_colorspace()) == "srgb",
                           display_gamma, metadata};
        return PendingFile(path, encode_png(path.string(), image.width, image.height, channels, bits, q.data(), tags,
                                            options.png_compression, options.threads));
    }
    oiio::EncodeRequest request{
        path.string(), image.width, image.height, channels, bits, q.data(), pipeline.output_colorspace(),
        display_gamma, metadata};
    std::string bytes;
    if (const std::string error = oiio::api().encode(request, bytes); !error.empty())
        throw RuntimeFailure(output_stage, path.string() + ": " + error);
    return PendingFile(path, bytes);
}

Image read_image(const std::filesystem::path& path) {
    if (is_exr(path) || has_exr_signature(path)) {
        const ExrPixels exr = read_exr(path);
        Image image(exr.width, exr.height, glm::vec4(0, 0, 0, 1));
        auto channel = [&](const char* name) {
            auto it = exr.channels.find(name);
            return it == exr.channels.end() ? nullptr : &it->second;
        };
        const std::vector<float>* grey = channel("Y");
        const std::vector<float>* rgba[4] = {channel("R"), channel("G"), channel("B"), channel("A")};
        for (int c = 0; c < 3; ++c) {
            if (!rgba[c]) rgba[c] = grey;
        }
        if (!rgba[0] && !rgba[1] && !rgba[2])
            throw InputError("input", path.string() + ": the EXR has no R, G, B or Y channel");
        for (std::size_t i = 0; i < image.pixels.size(); ++i) {
            for (int c = 0; c < 4; ++c) {
                if (rgba[c]) image.pixels[i][c] = (*rgba[c])[i];
            }
        }
        return image;
    }
    oiio::Pixels pixels;
    if (const std::string error = oiio::api().read_float(path.string(), pixels); !error.empty())
        throw InputError("input", path.string() + ": " + error);
    Image image(pixels.width, pixels.height, glm::vec4(0, 0, 0, 1));
    const int n = pixels.channels;
    for (std::size_t i = 0; i < image.pixels.size(); ++i) {
        glm::vec4& p = image.pixels[i];
        for (int c = 0; c < std::min(n, 4); ++c) p[c] = pixels.values[i * std::size_t(n) + std::size_t(c)];
        if (n == 1) p = glm::vec4(p.r, p.r, p.r, 1.0f);
    }
    return image;
}

DisplayFile read_display(const std::filesystem::path& path) {
    DisplayFile f;
    if (has_png_signature(path)) {
        PngCodes png = read_png(path);
        f = {png.width, png.height, png.channels, png.bits, std::move(png.codes), png.colorspace};
        return f;
    }
    oiio::Pixels pixels;
    if (const std::string error = oiio::api().read_codes(path.string(), pixels); !error.empty())
        throw InputError("input", path.string() + ": " + error);
    f = {pixels.width,     pixels.height, pixels.channels, pixels.bits == 16 ? 16 : 8, std::move(pixels.codes),
         pixels.colorspace};
    return f;
}

std::optional<std::map<std::string, std::string>> recorded_attributes(const std::filesystem::path& path) {
    if (has_exr_signature(path)) return exr_attributes(path);
    if (has_png_signature(path)) return png_text_chunks(path);
    return std::nullopt;
}

bool image_reads_whole(const std::filesystem::path& path) {
    try {
        if (has_exr_signature(path)) {
            read_exr(path);
            return true;
        }
        if (has_png_signature(path)) {
            read_png(path);
            return true;
        }
    } catch (const std::exception&) {
        return false;
    }
    return oiio::api().reads_whole(path.string());
}

bool can_write_image(const std::filesystem::path& path) {
    return is_png(path) || is_exr(path) || oiio::api().can_write(path.string());
}

}  // namespace shade
