#include "core/scene/image_decode.h"

#include <algorithm>
#include <csetjmp>
#include <cstdint>
#include <cstdio>  // before jpeglib.h, which uses FILE and size_t without declaring them
#include <cstring>
#include <limits>

#include <jpeglib.h>

#include <jerror.h>  // after jpeglib.h: its message codes need jpeglib's macros
#include <png.h>
#include <stb/stb_image.h>
#include <sys/mman.h>

#include "core/util/error.h"

namespace shade {
namespace {

bool is_png(const std::vector<unsigned char>& bytes) {
    return bytes.size() >= 8 && std::memcmp(bytes.data(), "\x89PNG\r\n\x1a\n", 8) == 0;
}
bool is_jpeg(const std::vector<unsigned char>& bytes) {
    return bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF;
}

[[noreturn]] void undecodable(const std::string& what, const std::string& why) {
    throw InputError("scene", what + " could not be decoded: " + why);
}

/// Room for width × height RGBA texels of `bits`, refused before allocating when the
/// header's size does not fit memory arithmetic.
void allocate(TextureCodes& codes, const std::string& what) {
    const std::size_t texels = std::size_t(codes.width) * std::size_t(codes.height);
    if (codes.width < 1 || codes.height < 1 || texels > std::numeric_limits<std::size_t>::max() / 8)
        undecodable(what,
                    "its header gives a size of " + std::to_string(codes.width) + "×" + std::to_string(codes.height));
    codes.data.resize(texels * 4 * std::size_t(codes.bits / 8));  // left uninitialised: the decoder writes it whole
}

// ---- JPEG through libjpeg-turbo --------------------------------------------------------

/// libjpeg reports errors through error_exit, which must not return: it longjmps back
/// to the step that called libjpeg, with the message kept.
struct JpegErrors {
    jpeg_error_mgr manager{};
    std::jmp_buf jump{};
    char message[JMSG_LENGTH_MAX] = {};
    bool ended_early = false;
};

void jpeg_fail(j_common_ptr info) {
    auto* errors = reinterpret_cast<JpegErrors*>(info->err);
    info->err->format_message(info, errors->message);
    std::longjmp(errors->jump, 1);
}

/// Warnings are not printed (libjpeg would write them to stderr); data that ends early,
/// which libjpeg fills with grey, is an error: the image is not what its file says.
void jpeg_warn(j_common_ptr info, int level) {
    if (level < 0 && info->err->msg_code == JWRN_JPEG_EOF) {
        reinterpret_cast<JpegErrors*>(info->err)->ended_early = true;
    }
}

/// A progressive JPEG's coefficients (128 bytes a block: 3 × an RGB image's bytes at
/// 4:4:4) sit in arrays libjpeg allocates with malloc and zeroes before the first scan.
/// On 4 KiB pages that zeroing was half of DamagedHelmet's progressive map's decode
/// (5,700 faults, ~10 µs each on the test VM). libjpeg's memory manager is a table of
/// methods an application may wrap: the wrapper notes each coefficient array asked
/// for, and once libjpeg has allocated them (before any is touched) advises huge pages
/// for their rows. Advice only: the memory and every value decoded stay libjpeg's.
struct CoefficientArrays {
    struct Array {
        jvirt_barray_ptr handle;
        JDIMENSION blocks_per_row, rows;
    };
    Array arrays[MAX_COMPONENTS];
    int count = 0;
    decltype(jpeg_memory_mgr::request_virt_barray) request = nullptr;
    decltype(jpeg_memory_mgr::realize_virt_arrays) realize = nullptr;
};

jvirt_barray_ptr request_coefficients(j_common_ptr info, int pool, boolean pre_zero, JDIMENSION blocks_per_row,
                                      JDIMENSION rows, JDIMENSION max_access) {
    auto* arrays = static_cast<CoefficientArrays*>(info->client_data);
    const jvirt_barray_ptr handle = arrays->request(info, pool, pre_zero, blocks_per_row, rows, max_access);
    if (arrays->count < MAX_COMPONENTS) arrays->arrays[arrays->count++] = {handle, blocks_per_row, rows};
    return handle;
}

void advise_huge_pages(const void* begin, std::size_t bytes) {
    constexpr std::uintptr_t huge = std::uintptr_t(2) << 20;
    const std::uintptr_t first = (reinterpret_cast<std::uintptr_t>(begin) + huge - 1) & ~(huge - 1);
    const std::uintptr_t last = (reinterpret_cast<std::uintptr_t>(begin) + bytes) & ~(huge - 1);
    if (last > first) madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
}

void realize_coefficients(j_common_ptr info) {
    auto* arrays = static_cast<CoefficientArrays*>(info->client_data);
    arrays->realize(info);
    for (int i = 0; i < arrays->count; ++i) {
        const CoefficientArrays::Array& a = arrays->arrays[i];
        if (a.rows == 0) continue;
        // Zero rows from row 0, read-only: libjpeg returns its row table and touches nothing.
        // Rows come in chunks of contiguous blocks (one chunk below 1 GB): advised run by run.
        const JBLOCKARRAY rows = info->mem->access_virt_barray(info, a.handle, 0, 0, FALSE);
        const std::size_t row_bytes = std::size_t(a.blocks_per_row) * sizeof(JBLOCK);
        JDIMENSION run = 0;
        for (JDIMENSION r = 1; r <= a.rows; ++r) {
            if (r < a.rows && reinterpret_cast<const unsigned char*>(rows[r]) ==
                                  reinterpret_cast<const unsigned char*>(rows[r - 1]) + row_bytes)
                continue;
            advise_huge_pages(rows[run], std::size_t(r - run) * row_bytes);
            run = r;
        }
    }
}

struct JpegDecoder {
    jpeg_decompress_struct info{};
    JpegErrors errors;
    CoefficientArrays coefficients;
    JpegDecoder() {
        info.err = jpeg_std_error(&errors.manager);
        errors.manager.error_exit = jpeg_fail;
        errors.manager.emit_message = jpeg_warn;
        jpeg_create_decompress(&info);
        info.client_data = &coefficients;
        coefficients.request = info.mem->request_virt_barray;
        coefficients.realize = info.mem->realize_virt_arrays;
        info.mem->request_virt_barray = request_coefficients;
        info.mem->realize_virt_arrays = realize_coefficients;
    }
    ~JpegDecoder() { jpeg_destroy_decompress(&info); }
    JpegDecoder(const JpegDecoder&) = delete;
    JpegDecoder& operator=(const JpegDecoder&) = delete;
};

// Each step that calls libjpeg sits behind its own setjmp and grows no container, so
// that a longjmp crosses no destructor.

/// Reads the header and starts decompression to RGBA; false on an error, or when
/// libjpeg cannot give RGB (CMYK and YCCK images, which stb_image reads).
bool jpeg_start(JpegDecoder& d, const std::vector<unsigned char>& bytes, bool& rgb_possible) {
    if (setjmp(d.errors.jump)) return false;
    jpeg_mem_src(&d.info, bytes.data(), static_cast<unsigned long>(bytes.size()));
    jpeg_read_header(&d.info, TRUE);
    rgb_possible = d.info.jpeg_color_space != JCS_CMYK && d.info.jpeg_color_space != JCS_YCCK;
    if (!rgb_possible) return true;
    d.info.out_color_space = JCS_EXT_RGBA;  // alpha written as 255
    jpeg_start_decompress(&d.info);
    return true;
}

bool jpeg_rows(JpegDecoder& d, unsigned char* out) {
    if (setjmp(d.errors.jump)) return false;
    const std::size_t stride = std::size_t(d.info.output_width) * 4;
    while (d.info.output_scanline < d.info.output_height) {
        JSAMPROW row[4];
        const JDIMENSION at = d.info.output_scanline;
        const JDIMENSION want = std::min<JDIMENSION>(4, d.info.output_height - at);
        for (JDIMENSION i = 0; i < want; ++i) row[i] = out + std::size_t(at + i) * stride;
        jpeg_read_scanlines(&d.info, row, want);
    }
    jpeg_finish_decompress(&d.info);
    return true;
}

/// The image through libjpeg-turbo, or false when stb_image should read it (CMYK).
bool decode_jpeg(const std::vector<unsigned char>& bytes, const std::string& what, TextureCodes& codes) {
    JpegDecoder d;
    bool rgb_possible = true;
    if (!jpeg_start(d, bytes, rgb_possible))
        undecodable(what, std::string("the JPEG is damaged (") + d.errors.message + ")");
    if (!rgb_possible) return false;
    if (d.info.output_components != 4)
        undecodable(what, "libjpeg-turbo gave " + std::to_string(d.info.output_components) + " channels, not RGBA");
    codes.width = int(d.info.output_width);
    codes.height = int(d.info.output_height);
    codes.bits = 8;
    allocate(codes, what);
    if (!jpeg_rows(d, codes.data.data()))
        undecodable(what, std::string("the JPEG is damaged (") + d.errors.message + ")");
    if (d.errors.ended_early) undecodable(what, "the JPEG's data ends before its last row");
    return true;
}

// ---- PNG through libpng ----------------------------------------------------------------

struct PngSource {
    const unsigned char* data;
    std::size_t size, at;
    std::string error;
};

void png_fail(png_structp png, png_const_charp message) {
    static_cast<PngSource*>(png_get_error_ptr(png))->error = message;
    png_longjmp(png, 1);
}
void png_ignore_warning(png_structp, png_const_charp) {}

void png_read_memory(png_structp png, png_bytep out, png_size_t length) {
    auto* source = static_cast<PngSource*>(png_get_io_ptr(png));
    if (length > source->size - source->at) png_error(png, "the file ends before its image data does");
    std::memcpy(out, source->data + source->at, length);
    source->at += length;
}

struct PngDecoder {
    png_structp png = nullptr;
    png_infop info = nullptr;
    ~PngDecoder() { png_destroy_read_struct(&png, info ? &info : nullptr, nullptr); }
};

/// Reads the chunks before the image data and sets the expansions to RGBA as stb_image
/// makes it: palettes to RGB, grey to RGB, bit depths below 8 scaled to 8, tRNS to
/// alpha, opaque alpha added, 16 bits kept and little-endian. No gamma is applied (stb
/// applies none: glTF says what the codes mean).
bool png_start(PngDecoder& d, TextureCodes& codes) {
    if (setjmp(png_jmpbuf(d.png))) return false;
    png_read_info(d.png, d.info);
    png_set_expand(d.png);
    png_set_gray_to_rgb(d.png);
    const bool sixteen = png_get_bit_depth(d.png, d.info) == 16;
    png_set_add_alpha(d.png, sixteen ? 0xFFFF : 0xFF, PNG_FILLER_AFTER);
    if (sixteen) png_set_swap(d.png);
    png_set_interlace_handling(d.png);
    png_read_update_info(d.png, d.info);
    codes.width = int(png_get_image_width(d.png, d.info));
    codes.height = int(png_get_image_height(d.png, d.info));
    codes.bits = png_get_bit_depth(d.png, d.info);
    return png_get_channels(d.png, d.info) == 4 && (codes.bits == 8 || codes.bits == 16) &&
           png_get_rowbytes(d.png, d.info) == std::size_t(codes.width) * 4 * std::size_t(codes.bits / 8);
}

bool png_rows(PngDecoder& d, png_bytepp rows) {
    if (setjmp(png_jmpbuf(d.png))) return false;
    png_read_image(d.png, rows);
    png_read_end(d.png, nullptr);
    return true;
}

void decode_png(const std::vector<unsigned char>& bytes, const std::string& what, TextureCodes& codes) {
    PngSource source{bytes.data(), bytes.size(), 0, {}};
    PngDecoder d;
    d.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &source, png_fail, png_ignore_warning);
    if (d.png) d.info = png_create_info_struct(d.png);
    if (!d.info) undecodable(what, "libpng could not start");
    png_set_read_fn(d.png, &source, png_read_memory);
    if (!png_start(d, codes)) {
        undecodable(what, source.error.empty() ? "libpng could not lay it out as RGBA"
                                               : "the PNG is damaged (" + source.error + ")");
    }
    allocate(codes, what);
    const std::size_t stride = std::size_t(codes.width) * 4 * std::size_t(codes.bits / 8);
    std::vector<png_bytep> rows(std::size_t(codes.height));
    for (std::size_t y = 0; y < rows.size(); ++y) rows[y] = codes.data.data() + y * stride;
    if (!png_rows(d, rows.data())) undecodable(what, "the PNG is damaged (" + source.error + ")");
}

}  // namespace

const char* image_decoder_for(const std::vector<unsigned char>& bytes) {
    return is_png(bytes) ? "libpng" : is_jpeg(bytes) ? "libjpeg-turbo" : "stb_image";
}

TextureCodes decode_image_codes_with_stb(const std::vector<unsigned char>& bytes, const std::string& what) {
    if (bytes.size() > std::size_t(std::numeric_limits<int>::max()))
        undecodable(what, "the file is larger than stb_image reads (2 GiB)");
    // As tinygltf calls stb_image: 16 bits where the file has them, else 8; RGBA.
    const int size = int(bytes.size());
    int width = 0, height = 0, channels = 0, bits = 8;
    void* data = nullptr;
    if (stbi_is_16_bit_from_memory(bytes.data(), size)) {
        data = stbi_load_16_from_memory(bytes.data(), size, &width, &height, &channels, 4);
        bits = 16;
    }
    if (!data) {
        data = stbi_load_from_memory(bytes.data(), size, &width, &height, &channels, 4);
        bits = 8;
    }
    if (!data) undecodable(what, "shade reads PNG, JPEG, BMP, GIF, TGA, PSD, HDR and PNM images");
    TextureCodes codes;
    codes.width = width;
    codes.height = height;
    codes.bits = bits;
    try {
        allocate(codes, what);
    } catch (...) {
        stbi_image_free(data);
        throw;
    }
    std::memcpy(codes.data.data(), data, codes.data.size());
    stbi_image_free(data);
    return codes;
}

TextureCodes decode_image_codes(const std::vector<unsigned char>& bytes, const std::string& what) {
    TextureCodes codes;
    if (is_png(bytes)) {
        decode_png(bytes, what, codes);
        return codes;
    }
    if (is_jpeg(bytes) && decode_jpeg(bytes, what, codes)) return codes;
    return decode_image_codes_with_stb(bytes, what);
}

}  // namespace shade
