// PNG files through libpng. The display image of every `shade render` is a PNG by
// default; writing it through OpenImageIO would cost each run OpenImageIO's start-up
// (see core/output/exr_file.h), so libpng, which OpenImageIO's own PNG plugin uses, is
// called directly. Other display formats go through OpenImageIO (core/output/oiio_bridge.h).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace shade {

/// How a PNG says what its codes mean.
struct PngTags {
    std::string colorspace;  ///< written as the text chunk oiio:ColorSpace, as OpenImageIO does
    bool srgb = false;       ///< sRGB, gAMA and cHRM chunks
    float gamma = 0.0f;      ///< > 0: a gAMA chunk of 1/gamma (a display of that gamma)
    std::map<std::string, std::string> text;
};

/// How hard zlib works on PNG data: `png_fast` (the default), or a zlib level 1-9.
/// Measured on a dithered 1920×1080 render (8 bits, the default output; noise to
/// zlib's matcher): zlib level 6 with libpng's adaptive filters took 758 ms for
/// 1.83 MB; the Sub filter with run-length matching (Z_RLE) 80 ms for 1.76 MB. On an
/// undithered render with flat areas, Z_RLE's file is ~1.4× level 6's (33 vs 24 kB)
/// at half the time: a level buys the smaller file (output.png_compression). `fast`
/// deflates bands of rows in parallel into one zlib stream (png_file.cpp).
inline constexpr int png_fast = 0;
inline constexpr int default_png_compression = png_fast;

/// The bytes of a PNG of 3 (RGB) or 4 (RGBA, straight alpha) channels of 8 or 16
/// bits from `codes` (channels per pixel, row by row), compressed as `compression`
/// says (png_fast or a zlib level), `png_fast` on `threads` threads (the same bytes
/// for any count). Throws RuntimeFailure naming `name`.
std::string encode_png(const std::string& name, int width, int height, int channels, int bits,
                       const std::uint16_t* codes, const PngTags& tags, int compression, int threads = 1);

struct PngCodes {
    int width = 0, height = 0, channels = 0, bits = 0;
    std::vector<std::uint16_t> codes;  ///< as stored (palettes and low bit depths expanded)
    std::map<std::string, std::string> text;
    std::string colorspace;  ///< oiio:ColorSpace, else "sRGB" for an sRGB chunk, else empty
};

/// Reads a PNG whole. Throws InputError("input", ...) naming the file.
PngCodes read_png(const std::filesystem::path& path);

/// A PNG's text chunks before its image data, or none when it is not a readable PNG.
std::optional<std::map<std::string, std::string>> png_text_chunks(const std::filesystem::path& path);

/// Whether the file starts as a PNG does.
bool has_png_signature(const std::filesystem::path& path);

}  // namespace shade
