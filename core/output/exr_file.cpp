#include "core/output/exr_file.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <mutex>
#include <thread>

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfThreading.h>

#include "core/util/error.h"

namespace shade {
namespace {

struct NamedCompression {
    const char* name;
    Imf::Compression value;
};
constexpr NamedCompression compressions[] = {
    {"none", Imf::NO_COMPRESSION},   {"rle", Imf::RLE_COMPRESSION},   {"zips", Imf::ZIPS_COMPRESSION},
    {"zip", Imf::ZIP_COMPRESSION},   {"piz", Imf::PIZ_COMPRESSION},   {"pxr24", Imf::PXR24_COMPRESSION},
    {"b44", Imf::B44_COMPRESSION},   {"b44a", Imf::B44A_COMPRESSION}, {"dwaa", Imf::DWAA_COMPRESSION},
    {"dwab", Imf::DWAB_COMPRESSION},
};

std::optional<Imf::Compression> compression_named(const std::string& name) {
    for (const NamedCompression& c : compressions) {
        if (name == c.name) return c.value;
    }
    return std::nullopt;
}

/// An OpenEXR output stream into memory: the file is encoded whole before any byte
/// reaches the disk (see PendingFile), so no codec error path meets a full disk.
class MemoryStream final : public Imf::OStream {
public:
    explicit MemoryStream(const std::string& name) : Imf::OStream(name.c_str()) {}
    void write(const char c[], int n) override {
        if (position_ + std::size_t(n) > bytes_.size()) bytes_.resize(position_ + std::size_t(n));
        std::memcpy(bytes_.data() + position_, c, std::size_t(n));
        position_ += std::size_t(n);
    }
    uint64_t tellp() override { return position_; }
    void seekp(uint64_t pos) override { position_ = std::size_t(pos); }
    std::string take() { return std::move(bytes_); }
    /// Room for the whole file at once: growing by doubling copied it and touched twice
    /// its pages (fresh pages cost ~10 µs each on the test VM); untouched room costs none.
    void reserve(std::size_t bytes) { bytes_.reserve(bytes); }

private:
    std::string bytes_;
    std::size_t position_ = 0;
};

/// OpenEXR's thread pool is process-wide; sized once, before the first write.
int exr_threads(int requested) {
    static std::once_flag once;
    static int threads = 0;
    std::call_once(once, [&] {
        threads = requested > 0 ? requested : int(std::max(1u, std::thread::hardware_concurrency()));
        Imf::setGlobalThreadCount(threads);
    });
    return threads;
}

}  // namespace

bool is_exr_compression(const std::string& name) { return compression_named(name).has_value(); }

std::string encode_exr(const std::string& name, int width, int height, const std::vector<ExrChannel>& channels,
                       const std::map<std::string, std::string>& attributes, const ExrEncoding& encoding) {
    const auto compression = compression_named(encoding.compression);
    if (!compression)
        throw RuntimeFailure("output", name + ": no EXR compression is called '" + encoding.compression + "'");
    try {
        Imf::Header header(width, height);
        header.compression() = *compression;
        // zlib's fastest level for zip and zips: on DamagedHelmet's 1080p float RGBA, 58 ms
        // and 2.64 MB on 2 threads against OpenEXR's default level 4's 80 ms and 2.53 MB (96
        // against 138 ms on one); the pixels are the same, the file 4 % larger
        // (docs/performance.md has every compression's figures).
        header.zipCompressionLevel() = 1;
        for (const auto& [key, value] : attributes) header.insert(key, Imf::StringAttribute(value));
        // Every EXR shade writes is linear Rec. 709 with a D65 white: said in the standard
        // attribute OpenColorIO, Nuke and oiiotool read (Imf::Chromaticities' default).
        Imf::addChromaticities(header, Imf::Chromaticities());
        Imf::FrameBuffer frame;
        // OpenEXR converts pixel types when reading only: half channels are written
        // from half copies (Imath's conversion rounds to nearest even).
        const std::size_t pixels = std::size_t(width) * std::size_t(height);
        std::vector<std::vector<Imath::half>> halves;
        halves.reserve(channels.size());
        for (const ExrChannel& c : channels) {
            header.channels().insert(c.name, Imf::Channel(encoding.half ? Imf::HALF : Imf::FLOAT));
            if (encoding.half) {
                std::vector<Imath::half>& h = halves.emplace_back(pixels);
                for (std::size_t i = 0; i < pixels; ++i) h[i] = Imath::half(c.base[i * c.stride]);
                frame.insert(c.name, Imf::Slice(Imf::HALF, reinterpret_cast<char*>(h.data()), sizeof(Imath::half),
                                                sizeof(Imath::half) * std::size_t(width)));
                continue;
            }
            char* base = reinterpret_cast<char*>(const_cast<float*>(c.base));
            frame.insert(c.name, Imf::Slice(Imf::FLOAT, base, sizeof(float) * c.stride,
                                            sizeof(float) * c.stride * std::size_t(width)));
        }
        MemoryStream stream(name);
        // At most the raw pixels (OpenEXR stores a block raw when compression would grow it),
        // the line offsets and the header.
        const std::size_t raw = channels.size() * pixels * (encoding.half ? 2 : 4) + 8 * std::size_t(height);
        stream.reserve(raw + (std::size_t(64) << 10));  // a hint: larger attributes grow it
        {
            Imf::OutputFile file(stream, header, exr_threads(encoding.threads));
            file.setFrameBuffer(frame);
            file.writePixels(height);
        }  // the destructor writes the line offsets
        return stream.take();
    } catch (const std::exception& e) {
        throw RuntimeFailure("output", name + ": " + e.what());
    }
}

ExrPixels read_exr(const std::filesystem::path& path) {
    try {
        Imf::InputFile file(path.c_str(), exr_threads(0));
        const Imf::Header& header = file.header();
        const Imath::Box2i window = header.dataWindow();
        ExrPixels out;
        out.width = window.max.x - window.min.x + 1;
        out.height = window.max.y - window.min.y + 1;
        const std::size_t pixels = std::size_t(out.width) * std::size_t(out.height);
        Imf::FrameBuffer frame;
        for (auto c = header.channels().begin(); c != header.channels().end(); ++c) {
            std::vector<float>& values = out.channels[c.name()];
            values.assign(pixels, 0.0f);
            // The slice's origin is the data window's: OpenEXR addresses base + x·xs + y·ys.
            char* origin = reinterpret_cast<char*>(values.data()) -
                           (std::ptrdiff_t(window.min.x) + std::ptrdiff_t(window.min.y) * out.width) *
                               std::ptrdiff_t(sizeof(float));
            frame.insert(c.name(),
                         Imf::Slice(Imf::FLOAT, origin, sizeof(float), sizeof(float) * std::size_t(out.width)));
        }
        file.setFrameBuffer(frame);
        file.readPixels(window.min.y, window.max.y);
        return out;
    } catch (const std::exception& e) {
        throw InputError("input", path.string() + ": " + e.what());
    }
}

std::optional<std::array<float, 8>> exr_chromaticities(const std::filesystem::path& path) {
    try {
        Imf::InputFile file(path.c_str());
        if (!Imf::hasChromaticities(file.header())) return std::nullopt;
        const Imf::Chromaticities& c = Imf::chromaticities(file.header());
        return std::array<float, 8>{c.red.x, c.red.y, c.green.x, c.green.y, c.blue.x, c.blue.y, c.white.x, c.white.y};
    } catch (const std::exception& e) {
        throw InputError("input", path.string() + ": " + one_line(e.what()));
    }
}

std::optional<std::map<std::string, std::string>> exr_attributes(const std::filesystem::path& path) {
    try {
        Imf::InputFile file(path.c_str(), 1);
        std::map<std::string, std::string> out;
        for (auto a = file.header().begin(); a != file.header().end(); ++a) {
            if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&a.attribute())) out[a.name()] = s->value();
        }
        return out;
    } catch (const std::exception&) {
        return std::nullopt;
    }
}

bool has_exr_signature(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    unsigned char magic[4] = {};
    in.read(reinterpret_cast<char*>(magic), 4);
    return in && magic[0] == 0x76 && magic[1] == 0x2f && magic[2] == 0x31 && magic[3] == 0x01;
}

}  // namespace shade
