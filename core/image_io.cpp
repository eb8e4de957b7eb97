#include "core/image_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "core/error.h"

namespace shade {
namespace {

constexpr const char* stage = "output";

/// Encodes `pixels` (in `data_format`; OpenImageIO converts to the spec's format)
/// into the bytes of the file `target` names, then writes them under a temporary name.
PendingFile write_with_oiio(const std::filesystem::path& target, OIIO::ImageSpec spec, OIIO::TypeDesc data_format,
                            const void* pixels) {
    auto out = OIIO::ImageOutput::create(target.string());
    if (!out) throw RuntimeFailure(stage, target.string() + ": no image format writes this extension: " + OIIO::geterror());
    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput memory(bytes);
    OIIO::Filesystem::IOProxy* proxy = &memory;
    spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
    if (!out->open(target.string(), spec) || !out->write_image(data_format, pixels) || !out->close()) {
        throw RuntimeFailure(stage, target.string() + ": " + out->geterror());
    }
    out->geterror();  // TIFF notes a missing Exif block even on success
    return PendingFile(target, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace

PendingFile write_exr(const std::filesystem::path& path, const Image& image, const std::vector<ExrLayer>& layers,
                      const std::map<std::string, std::string>& metadata, const ExrOptions& options, ExrReport* report) {
    std::size_t channels = 4;
    for (const ExrLayer& l : layers) channels += l.channels.size();
    OIIO::ImageSpec spec(image.width, image.height, int(channels), options.half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"R", "G", "B", "A"};
    for (const ExrLayer& l : layers) {
        for (const std::string& c : l.channels) spec.channelnames.push_back(l.name + "." + c);
    }
    spec.alpha_channel = 3;
    spec.attribute("compression", options.compression);
    spec.attribute("oiio:ColorSpace", "lin_rec709");
    // OIIO stamps the write time as capDate when DateTime is unset: an empty one keeps
    // the bytes a function of the inputs alone (same inputs, same file).
    spec.attribute("DateTime", "");
    for (const auto& [key, value] : metadata) spec.attribute(key, value);
    const std::size_t pixels = std::size_t(image.width) * std::size_t(image.height);
    std::vector<float> data(pixels * channels);
    for (std::size_t i = 0; i < pixels; ++i) {
        float* out = &data[i * channels];
        for (int c = 0; c < 4; ++c) out[c] = image.pixels[i][c];
        std::size_t k = 4;
        for (const ExrLayer& l : layers) {
            for (std::size_t c = 0; c < l.channels.size(); ++c) out[k++] = l.values[i * l.channels.size() + c];
        }
    }
    if (options.half) {
        // Half holds at most 65504: clamp finite values beyond it rather than let the
        // conversion turn them into inf, and say how many there were.
        constexpr float half_max = 65504.0f;
        std::size_t clamped = 0;
        for (float& v : data) {
            if (std::isfinite(v) && std::abs(v) > half_max) {
                v = std::copysign(half_max, v);
                ++clamped;
            }
        }
        if (report) report->clamped_to_half = clamped;
    }
    return write_with_oiio(path, spec, OIIO::TypeDesc::FLOAT, data.data());
}

bool is_jpeg(const std::filesystem::path& path) {
    const std::string ext = path.extension().string();
    return ext == ".jpg" || ext == ".jpeg" || ext == ".JPG" || ext == ".JPEG";
}

void check_display_size(const std::filesystem::path& path, int width, int height) {
    constexpr int jpeg_max_side = 65500;
    if (is_jpeg(path) && (width > jpeg_max_side || height > jpeg_max_side)) {
        throw InputError("arguments", path.string() + ": JPEG holds at most " + std::to_string(jpeg_max_side) + " pixels on a side, not " +
                                          std::to_string(width) + "×" + std::to_string(height) + "; use .png or .tif");
    }
}

PendingFile write_display(const std::filesystem::path& path, const Image& image, const DisplayPipeline& pipeline,
                          const DisplayOptions& options, const std::map<std::string, std::string>& metadata) {
    check_display_size(path, image.width, image.height);
    const std::size_t pixels = std::size_t(image.width) * std::size_t(image.height);
    std::vector<float> rgb(pixels * 3);
    std::vector<float> alpha(pixels);
    for (std::size_t i = 0; i < pixels; ++i) {
        const glm::vec4& p = image.pixels[i];
        const float a = std::isnan(p.a) ? 0.0f : std::clamp(p.a, 0.0f, 1.0f);
        // Display files hold straight (unassociated) colour.
        const float inv = a > 0.0f ? 1.0f / a : 0.0f;
        for (int c = 0; c < 3; ++c) rgb[3 * i + std::size_t(c)] = a > 0.0f ? p[c] * inv : 0.0f;
        alpha[i] = a;
    }
    pipeline.apply(rgb.data(), pixels);
    const bool jpeg = is_jpeg(path);
    const int bits = jpeg ? 8 : options.bits;
    const int channels = jpeg ? 3 : 4;  // JPEG has no alpha
    std::vector<float> codes(pixels * std::size_t(channels));
    for (std::size_t i = 0; i < pixels; ++i) {
        float* out = &codes[i * std::size_t(channels)];
        for (int c = 0; c < 3; ++c) out[c] = rgb[3 * i + std::size_t(c)];
        if (channels == 4) out[3] = alpha[i];
    }
    const std::vector<std::uint16_t> q = quantise(codes, image.width, channels, bits, options.dither);
    OIIO::ImageSpec spec(image.width, image.height, channels, bits == 16 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8);
    if (channels == 4) {
        spec.alpha_channel = 3;
        // The colour is already straight (divided by alpha above): without this, OIIO's
        // PNG and TIFF writers take it for premultiplied and divide it by alpha again.
        spec.attribute("oiio:UnassociatedAlpha", 1);
    }
    spec.attribute("oiio:ColorSpace", pipeline.output_colorspace());
    for (const auto& [key, value] : metadata) spec.attribute(key, value);
    if (pipeline.settings().transform.kind == TransformKind::gamma) {
        spec.attribute("oiio:Gamma", float(pipeline.settings().transform.model.gamma));
    }
    if (bits == 16) return write_with_oiio(path, spec, OIIO::TypeDesc::UINT16, q.data());
    const std::vector<std::uint8_t> bytes(q.begin(), q.end());
    return write_with_oiio(path, spec, OIIO::TypeDesc::UINT8, bytes.data());
}

Image read_image(const std::filesystem::path& path) {
    auto in = OIIO::ImageInput::open(path.string());
    if (!in) throw InputError("input", path.string() + ": " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    Image image(spec.width, spec.height, glm::vec4(0, 0, 0, 1));
    std::vector<float> data(std::size_t(spec.width) * std::size_t(spec.height) * std::size_t(spec.nchannels));
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, data.data())) {
        throw InputError("input", path.string() + ": " + in->geterror());
    }
    const int n = spec.nchannels;
    for (std::size_t i = 0; i < image.pixels.size(); ++i) {
        glm::vec4& p = image.pixels[i];
        for (int c = 0; c < std::min(n, 4); ++c) p[c] = data[i * std::size_t(n) + std::size_t(c)];
        if (n == 1) p = glm::vec4(p.r, p.r, p.r, 1.0f);
    }
    return image;
}

DisplayFile read_display(const std::filesystem::path& path) {
    // The codes as stored: OIIO would otherwise premultiply a PNG's colour by its alpha.
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path.string(), &config);
    if (!in) throw InputError("input", path.string() + ": " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    DisplayFile f;
    f.width = spec.width;
    f.height = spec.height;
    f.channels = spec.nchannels;
    f.bits = spec.format == OIIO::TypeDesc::UINT16 ? 16 : 8;
    f.colorspace = spec.get_string_attribute("oiio:ColorSpace");
    f.codes.resize(std::size_t(spec.width) * std::size_t(spec.height) * std::size_t(spec.nchannels));
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT16, f.codes.data())) {
        throw InputError("input", path.string() + ": " + in->geterror());
    }
    if (f.bits == 8) {
        for (auto& c : f.codes) c = std::uint16_t(c / 257);  // OIIO widened 8 to 16 bits as c·257
    }
    return f;
}

std::optional<std::pair<int, int>> encoded_image_size(const unsigned char* bytes, std::size_t size) {
    const char* format = nullptr;
    if (size >= 8 && std::memcmp(bytes, "\x89PNG\r\n\x1a\n", 8) == 0) format = "png";
    else if (size >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF) format = "jpeg";
    if (!format) return std::nullopt;
    OIIO::Filesystem::IOMemReader memory(const_cast<unsigned char*>(bytes), size);
    OIIO::Filesystem::IOProxy* proxy = &memory;
    OIIO::ImageSpec config;
    config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
    auto in = OIIO::ImageInput::create(format, false, &config);
    OIIO::ImageSpec spec;
    if (!in || !in->open(std::string("memory.") + format, spec, config)) {
        OIIO::geterror();
        return std::nullopt;
    }
    return std::make_pair(spec.width, spec.height);
}

bool image_reads_whole(const std::filesystem::path& path) {
    auto in = OIIO::ImageInput::open(path.string());
    if (!in) {
        OIIO::geterror();
        return false;
    }
    const OIIO::ImageSpec& spec = in->spec();
    std::vector<float> data(std::size_t(spec.width) * std::size_t(spec.height) * std::size_t(spec.nchannels));
    const bool ok = in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, data.data());
    const std::string error = in->geterror();  // libjpeg reports a truncated file only here
    return ok && error.empty();
}

bool can_write_image(const std::filesystem::path& path) {
    auto out = OIIO::ImageOutput::create(path.string());
    return bool(out);
}

}  // namespace shade
