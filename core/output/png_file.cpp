#include "core/output/png_file.h"

#include <atomic>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>

#include <png.h>
#include <zlib.h>

#include "core/util/error.h"
#include "core/util/parallel.h"
#include "core/util/uninitialized.h"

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

/// The image data of a `png_fast` PNG: every row Sub-filtered and deflated with run-length
/// matching, in bands of rows on `threads` threads, as pigz does: each band a raw deflate
/// stream primed with the 32 KiB of filtered rows before it (so the ratio is a serial
/// stream's), ended by a sync flush, the last by the final block; one zlib header before
/// them and the adler32 of all the rows (combined band by band) after. zlib has no
/// parallel mode, and libpng compresses row by row on one thread: at 1080p this took
/// 100 ms of a 170 ms PNG write. The bands are fixed by the image, not the threads, so
/// the bytes are the same for any thread count.
std::string fast_image_data(int width, int height, int channels, int bits, const std::uint16_t* codes, int threads) {
    const std::size_t values = std::size_t(width) * std::size_t(channels), bpp = std::size_t(channels * bits / 8);
    const std::size_t row_bytes = values * std::size_t(bits / 8), filtered_row = row_bytes + 1;
    constexpr std::size_t window = 32768, band_bytes = std::size_t(256) << 10;
    const std::size_t band_rows = std::max<std::size_t>(1, band_bytes / filtered_row);
    const std::size_t primer_rows = (window + filtered_row - 1) / filtered_row;
    const std::size_t bands = (std::size_t(height) + band_rows - 1) / band_rows;
    // Each band's deflate output at its own offset in one buffer (room for zlib's bound),
    // gathered in order below; each worker filters into one buffer of its own, reused band
    // after band (fresh pages cost ~10 µs each on the test VM).
    z_stream probe{};
    deflateInit2(&probe, 1, Z_DEFLATED, -15, 8, Z_RLE);
    const std::size_t band_bound = deflateBound(&probe, uLong(band_rows * filtered_row)) + 64;
    deflateEnd(&probe);
    UninitializedVector<char> compressed(bands * band_bound);
    std::vector<std::size_t> compressed_bytes(bands);
    std::vector<uLong> sums(bands);
    std::vector<std::size_t> lengths(bands);
    std::atomic<bool> failed{false};
    std::atomic<std::size_t> next_band{0};
    const int workers = int(std::min<std::size_t>(std::size_t(std::max(threads, 1)), bands));
    parallel_for(std::size_t(workers), workers, [&](std::size_t) {
        std::vector<png_byte> filtered((band_rows + primer_rows) * filtered_row), packed(row_bytes);
        for (std::size_t b; (b = next_band.fetch_add(1)) < bands;) {
            const std::size_t y0 = b * band_rows, y1 = std::min(std::size_t(height), y0 + band_rows);
            const std::size_t p0 = y0 > primer_rows ? y0 - primer_rows : 0;
            for (std::size_t y = p0; y < y1; ++y) {
                pack_row(codes + y * values, values, bits, packed.data());
                png_byte* out = filtered.data() + (y - p0) * filtered_row;
                out[0] = PNG_FILTER_VALUE_SUB;
                for (std::size_t i = 0; i < row_bytes; ++i)
                    out[1 + i] = png_byte(i < bpp ? packed[i] : packed[i] - packed[i - bpp]);
            }
            const std::size_t primer = (y0 - p0) * filtered_row, length = (y1 - y0) * filtered_row;
            z_stream z{};
            bool ok = deflateInit2(&z, 1, Z_DEFLATED, -15, 8, Z_RLE) == Z_OK;
            if (ok && primer > 0) {
                const std::size_t dictionary = std::min(primer, window);
                ok = deflateSetDictionary(&z, filtered.data() + primer - dictionary, uInt(dictionary)) == Z_OK;
            }
            z.next_in = filtered.data() + primer;
            z.avail_in = uInt(length);
            z.next_out = reinterpret_cast<Bytef*>(compressed.data() + b * band_bound);
            z.avail_out = uInt(band_bound);
            const bool last = b + 1 == bands;
            ok = ok && deflate(&z, last ? Z_FINISH : Z_SYNC_FLUSH) == (last ? Z_STREAM_END : Z_OK) && z.avail_in == 0;
            compressed_bytes[b] = band_bound - z.avail_out;
            deflateEnd(&z);
            if (!ok) failed = true;
            sums[b] = adler32(adler32(0, nullptr, 0), filtered.data() + primer, uInt(length));
            lengths[b] = length;
        }
    });
    if (failed) throw RuntimeFailure("output", "zlib could not compress the image");
    std::string data = "\x78\x01";  // deflate, 32 KiB window, fastest level: a valid zlib header
    uLong sum = adler32(0, nullptr, 0);
    std::size_t total = 2 + 4;
    for (std::size_t bytes : compressed_bytes) total += bytes;
    data.reserve(total);
    for (std::size_t b = 0; b < bands; ++b) {
        data.append(compressed.data() + b * band_bound, compressed_bytes[b]);
        sum = adler32_combine(sum, sums[b], z_off_t(lengths[b]));
    }
    for (int shift = 24; shift >= 0; shift -= 8) data += char((sum >> shift) & 0xFF);
    return data;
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
                      png_byte* row, const std::string* fast_data) {
    if (setjmp(png_jmpbuf(png))) return false;
    if (compression != png_fast) {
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
    if (fast_data) {
        // IDAT chunks of at most 1 MiB, then IEND: the chunks png_write_row and
        // png_write_end would write (every text chunk went before the image data).
        constexpr std::size_t chunk = std::size_t(1) << 20;
        for (std::size_t at = 0; at < fast_data->size(); at += chunk)
            png_write_chunk(png, reinterpret_cast<png_const_bytep>("IDAT"),
                            reinterpret_cast<png_const_bytep>(fast_data->data() + at),
                            std::min(chunk, fast_data->size() - at));
        png_write_chunk(png, reinterpret_cast<png_const_bytep>("IEND"), nullptr, 0);
        return true;
    }
    const std::size_t row_values = std::size_t(width) * std::size_t(channels);
    for (int y = 0; y < height; ++y) {
        pack_row(codes + std::size_t(y) * row_values, row_values, bits, row);
        png_write_row(png, row);
    }
    png_write_end(png, info);
    return true;
}

std::string encode_png(const std::string& name, int width, int height, int channels, int bits,
                       const std::uint16_t* codes, const PngTags& tags, int compression, int threads) {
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
    const std::string fast_data =
        compression == png_fast ? fast_image_data(width, height, channels, bits, codes, threads) : std::string();
    const bool ok = write_png(png, info, width, height, channels, bits, codes, tags, compression, text.data(),
                              int(text.size()), row.data(), compression == png_fast ? &fast_data : nullptr);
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
