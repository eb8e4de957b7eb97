#include "core/output/png_file.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>

#include <png.h>
#include <zlib.h>

#include "core/util/error.h"

namespace shade {
namespace {

/// libpng reports errors by longjmp; this turns them into a message the caller throws.
void on_error(png_structp png, png_const_charp message) {
    auto* text = static_cast<std::string*>(png_get_error_ptr(png));
    *text = message;
    png_longjmp(png, 1);
}
void on_warning(png_structp, png_const_charp) {}

void append(png_structp png, png_bytep data, png_size_t length) {
    auto* out = static_cast<std::string*>(png_get_io_ptr(png));
    out->append(reinterpret_cast<const char*>(data), length);
}
void no_flush(png_structp) {}

/// A row as libpng takes it: big-endian for 16 bits.
void pack_row(const std::uint16_t* codes, std::size_t count, int bits, png_byte* out) {
    if (bits == 16) {
        for (std::size_t i = 0; i < count; ++i) {
            out[2 * i] = png_byte(codes[i] >> 8);
            out[2 * i + 1] = png_byte(codes[i] & 0xFF);
        }
    } else {
        for (std::size_t i = 0; i < count; ++i) out[i] = png_byte(codes[i]);
    }
}

struct ReadStruct {
    png_structp png = nullptr;
    png_infop info = nullptr;
    std::string error;
    FILE* file = nullptr;
    ~ReadStruct() {
        png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
        if (file) std::fclose(file);
    }
};

std::map<std::string, std::string> text_of(png_structp png, png_infop info) {
    std::map<std::string, std::string> out;
    png_textp text = nullptr;
    const int n = png_get_text(png, info, &text, nullptr);
    for (int i = 0; i < n; ++i)
        out[text[i].key] =
            std::string(text[i].text, text[i].text_length ? text[i].text_length : std::strlen(text[i].text));
    return out;
}

/// Opens `path` and reads the chunks before the image data; false when it is no PNG.
bool open_png(ReadStruct& r, const std::filesystem::path& path) {
    r.file = std::fopen(path.c_str(), "rb");
    if (!r.file) {
        r.error = "cannot be opened";
        return false;
    }
    r.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &r.error, on_error, on_warning);
    r.info = png_create_info_struct(r.png);
    png_set_user_limits(r.png, 0x7fffffff, 0x7fffffff);
    if (setjmp(png_jmpbuf(r.png))) return false;
    png_init_io(r.png, r.file);
    png_read_info(r.png, r.info);
    return true;
}

}  // namespace

/// The libpng calls of encode_png, behind one setjmp with no container grown in
/// this frame (libpng's errors longjmp back to it); false on an error.
static bool write_png(png_structp png, png_infop info, int width, int height, int channels, int bits,
                      const std::uint16_t* codes, const PngTags& tags, int compression, png_text* text, int text_count,
                      png_byte* row) {
    if (setjmp(png_jmpbuf(png))) return false;
    if (compression == png_fast) {
        png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
        png_set_compression_strategy(png, Z_RLE);
        png_set_compression_level(png, 1);
    } else {
        // libpng would pick Z_FILTERED for filtered rows; OpenImageIO asked for the
        // default strategy, so level 6 writes the bytes shade wrote through it.
        png_set_compression_strategy(png, Z_DEFAULT_STRATEGY);
        png_set_compression_level(png, compression);
    }
    png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), bits,
                 channels == 4 ? PNG_COLOR_TYPE_RGB_ALPHA : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    if (tags.srgb)
        png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_ABSOLUTE);
    else if (tags.gamma > 0.0f)
        png_set_gAMA(png, info, 1.0 / double(tags.gamma));
    png_set_oFFs(png, info, 0, 0, PNG_OFFSET_PIXEL);  // as OpenImageIO wrote it: the same chunks as before
    if (text_count > 0) png_set_text(png, info, text, text_count);
    png_write_info(png, info);
    const std::size_t row_values = std::size_t(width) * std::size_t(channels);
    for (int y = 0; y < height; ++y) {
        pack_row(codes + std::size_t(y) * row_values, row_values, bits, row);
        png_write_row(png, row);
    }
    png_write_end(png, info);
    return true;
}

std::string encode_png(const std::string& name, int width, int height, int channels, int bits,
                       const std::uint16_t* codes, const PngTags& tags, int compression) {
    if ((channels != 3 && channels != 4) || (bits != 8 && bits != 16) || width < 1 || height < 1) {
        throw RuntimeFailure("output", name + ": PNG needs 3 or 4 channels of 8 or 16 bits");
    }
    std::vector<png_byte> row(std::size_t(width) * std::size_t(channels) * std::size_t(bits / 8));
    std::string out, error;
    out.reserve(row.size() * std::size_t(height) / 2);  // dithered renders compress to about half
    // Kept alive until png_write_info has copied them.
    std::vector<std::pair<std::string, std::string>> strings;
    if (!tags.colorspace.empty()) strings.emplace_back("oiio:ColorSpace", tags.colorspace);
    for (const auto& kv : tags.text) strings.push_back(kv);
    std::vector<png_text> text;
    for (auto& [key, value] : strings) {
        png_text t{};
        t.compression = PNG_TEXT_COMPRESSION_NONE;
        t.key = key.data();
        t.text = value.data();
        t.text_length = value.size();
        text.push_back(t);
    }
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, on_error, on_warning);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!info) {
        png_destroy_write_struct(&png, nullptr);
        throw RuntimeFailure("output", name + ": libpng could not start");
    }
    png_set_write_fn(png, &out, append, no_flush);
    const bool ok = write_png(png, info, width, height, channels, bits, codes, tags, compression, text.data(),
                              int(text.size()), row.data());
    png_destroy_write_struct(&png, &info);
    if (!ok) throw RuntimeFailure("output", name + ": " + (error.empty() ? "libpng failed" : error));
    return out;
}

// The steps that call libpng, each behind its own setjmp and with no container grown
// inside it: libpng's errors longjmp, which destructors and reallocations must not span.
static bool read_layout(ReadStruct& r, PngCodes& out, std::size_t& stride) {
    if (setjmp(png_jmpbuf(r.png))) return false;
    png_set_expand(r.png);  // palettes to RGB, low bit depths to 8, tRNS to alpha
    png_read_update_info(r.png, r.info);
    out.width = int(png_get_image_width(r.png, r.info));
    out.height = int(png_get_image_height(r.png, r.info));
    out.channels = png_get_channels(r.png, r.info);
    out.bits = png_get_bit_depth(r.png, r.info);
    stride = png_get_rowbytes(r.png, r.info);
    return true;
}

static bool read_rows(ReadStruct& r, int height, std::size_t stride, png_byte* rows) {
    if (setjmp(png_jmpbuf(r.png))) return false;
    for (int y = 0; y < height; ++y) png_read_row(r.png, rows + std::size_t(y) * stride, nullptr);
    png_read_end(r.png, r.info);
    return true;
}

PngCodes read_png(const std::filesystem::path& path) {
    ReadStruct r;
    if (!open_png(r, path)) throw InputError("input", path.string() + ": " + (r.error.empty() ? "not a PNG" : r.error));
    PngCodes out;
    std::size_t stride = 0;
    if (!read_layout(r, out, stride)) throw InputError("input", path.string() + ": " + r.error);
    std::vector<png_byte> rows(stride * std::size_t(out.height));
    if (!read_rows(r, out.height, stride, rows.data())) throw InputError("input", path.string() + ": " + r.error);
    out.text = text_of(r.png, r.info);
    int intent = 0;
    if (auto cs = out.text.find("oiio:ColorSpace"); cs != out.text.end())
        out.colorspace = cs->second;
    else if (png_get_sRGB(r.png, r.info, &intent))
        out.colorspace = "sRGB";
    const std::size_t values = std::size_t(out.width) * std::size_t(out.height) * std::size_t(out.channels);
    out.codes.resize(values);
    for (std::size_t i = 0; i < values; ++i) {
        out.codes[i] = out.bits == 16 ? std::uint16_t(rows[2 * i] << 8 | rows[2 * i + 1]) : rows[i];
    }
    return out;
}

std::optional<std::map<std::string, std::string>> png_text_chunks(const std::filesystem::path& path) {
    ReadStruct r;
    if (!open_png(r, path)) return std::nullopt;
    return text_of(r.png, r.info);
}

bool has_png_signature(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    char magic[8] = {};
    in.read(magic, 8);
    return in && std::memcmp(magic, "\x89PNG\r\n\x1a\n", 8) == 0;
}

}  // namespace shade
