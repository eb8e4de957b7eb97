#include "core/image_io.h"

#include <cmath>
#include <random>

#include <OpenImageIO/imageio.h>

#include "core/error.h"

namespace shade {
namespace {

constexpr const char* stage = "output";

std::filesystem::path temp_name_for(const std::filesystem::path& target) {
    // Hidden, in the same folder (so the rename is atomic), unique per process and
    // attempt, and ending in the real extension so tools that look at names still work.
    static std::mt19937_64 rng{std::random_device{}()};
    // Built by appending: GCC 12 misreports `"." + std::string&&` (-Wrestrict, bug 105651).
    std::string name = ".";
    name += target.filename().string();
    name += ".tmp" + std::to_string(rng() % 1000000000ULL);
    name += target.extension().string();
    return target.parent_path() / name;
}

void ensure_parent(const std::filesystem::path& path) {
    const std::filesystem::path parent = path.parent_path();
    if (parent.empty()) return;
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec) throw RuntimeFailure(stage, path.string() + ": cannot create folder " + parent.string() + ": " + ec.message());
}

void write_with_oiio(const std::filesystem::path& target, const std::filesystem::path& temp, const OIIO::ImageSpec& spec,
                     const void* pixels) {
    auto out = OIIO::ImageOutput::create(target.string());
    if (!out) throw RuntimeFailure(stage, target.string() + ": no image format writes this extension: " + OIIO::geterror());
    if (!out->open(temp.string(), spec)) throw RuntimeFailure(stage, target.string() + ": " + out->geterror());
    const bool ok = out->write_image(spec.format, pixels);
    const bool closed = out->close();
    if (!ok || !closed) {
        std::error_code ec;
        std::filesystem::remove(temp, ec);
        throw RuntimeFailure(stage, target.string() + ": " + out->geterror());
    }
}

}  // namespace

PendingFile::PendingFile(std::filesystem::path target) : target_(std::move(target)), temp_(temp_name_for(target_)) {}

PendingFile::PendingFile(PendingFile&& other) noexcept
    : target_(std::move(other.target_)), temp_(std::move(other.temp_)), committed_(other.committed_) {
    other.committed_ = true;
}

PendingFile::~PendingFile() {
    if (committed_) return;
    std::error_code ec;
    std::filesystem::remove(temp_, ec);
}

void PendingFile::commit() {
    std::error_code ec;
    std::filesystem::rename(temp_, target_, ec);
    if (ec) throw RuntimeFailure(stage, target_.string() + ": cannot move the finished file into place: " + ec.message());
    committed_ = true;
}

PendingFile write_exr(const std::filesystem::path& path, const Image& image, const std::map<std::string, std::string>& metadata) {
    ensure_parent(path);
    PendingFile file(path);
    OIIO::ImageSpec spec(image.width, image.height, 4, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"R", "G", "B", "A"};
    spec.alpha_channel = 3;
    spec.attribute("compression", "zip");
    spec.attribute("oiio:ColorSpace", "lin_rec709");
    for (const auto& [key, value] : metadata) spec.attribute(key, value);
    std::vector<float> pixels(std::size_t(image.width) * std::size_t(image.height) * 4);
    for (std::size_t i = 0; i < image.pixels.size(); ++i) {
        const glm::vec4& p = image.pixels[i];
        pixels[4 * i + 0] = p.r * p.a;
        pixels[4 * i + 1] = p.g * p.a;
        pixels[4 * i + 2] = p.b * p.a;
        pixels[4 * i + 3] = p.a;
    }
    write_with_oiio(path, file.temp_path(), spec, pixels.data());
    return file;
}

PendingFile write_display(const std::filesystem::path& path, const Image& image, const DisplayTransform& transform) {
    ensure_parent(path);
    PendingFile file(path);
    OIIO::ImageSpec spec(image.width, image.height, 4, OIIO::TypeDesc::UINT8);
    spec.alpha_channel = 3;
    spec.attribute("oiio:ColorSpace", transform.kind == TransformKind::srgb ? "sRGB" : transform.name());
    std::vector<std::uint8_t> pixels(std::size_t(image.width) * std::size_t(image.height) * 4);
    for (std::size_t i = 0; i < image.pixels.size(); ++i) {
        const glm::vec4& p = image.pixels[i];
        for (int c = 0; c < 3; ++c) pixels[4 * i + std::size_t(c)] = std::uint8_t(std::lround(transform.apply(p[c]) * 255.0f));
        const float a = std::isnan(p.a) ? 0.0f : std::clamp(p.a, 0.0f, 1.0f);
        pixels[4 * i + 3] = std::uint8_t(std::lround(a * 255.0f));
    }
    write_with_oiio(path, file.temp_path(), spec, pixels.data());
    return file;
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

bool can_write_image(const std::filesystem::path& path) {
    auto out = OIIO::ImageOutput::create(path.string());
    return bool(out);
}

}  // namespace shade
