// The texture decoders against stb_image, which decoded every texture before them: PNG
// to the same codes, JPEG within the stated tolerance, the rest through stb itself.
#include "core/scene/image_decode.h"

#include <algorithm>
#include <cstdio>  // before jpeglib.h
#include <cstdlib>
#include <random>

#include <jpeglib.h>
#include <png.h>

#include <gtest/gtest.h>

#include "core/config/config.h"
#include "core/output/metrics.h"
#include "core/render/plan.h"
#include "core/render/render.h"
#include "core/scene/scene.h"
#include "core/util/error.h"
#include "tests/test_util.h"

namespace shade {
namespace {

std::vector<unsigned char> bytes_of(const std::filesystem::path& path) {
    const std::string b = test::file_bytes(path);
    return {b.begin(), b.end()};
}

/// The image files under `folder` whose names end in one of `extensions`.
std::vector<std::filesystem::path> images_under(const std::filesystem::path& folder,
                                                std::initializer_list<const char*> extensions) {
    std::vector<std::filesystem::path> out;
    if (!std::filesystem::is_directory(folder)) return out;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(folder)) {
        std::string ext = entry.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
        if (std::find(extensions.begin(), extensions.end(), ext) != extensions.end()) out.push_back(entry.path());
    }
    std::sort(out.begin(), out.end());
    return out;
}

/// The bundled models' images, and those of $SHADE_SAMPLE_MODELS when it names a folder.
std::vector<std::filesystem::path> model_images(std::initializer_list<const char*> extensions) {
    std::vector<std::filesystem::path> out = images_under(test::models_dir(), extensions);
    if (const char* extra = std::getenv("SHADE_SAMPLE_MODELS")) {
        for (const auto& p : images_under(extra, extensions)) out.push_back(p);
    }
    return out;
}

/// The writer's fixtures are fixed: a libpng error writing one is the test's own bug.
[[noreturn]] void on_png_error(png_structp, png_const_charp message) {
    std::fprintf(stderr, "libpng refused a test image: %s\n", message);
    std::abort();
}
void append_png(png_structp png, png_bytep data, png_size_t length) {
    static_cast<std::vector<unsigned char>*>(png_get_io_ptr(png))
        ->insert(static_cast<std::vector<unsigned char>*>(png_get_io_ptr(png))->end(), data, data + length);
}

struct PngLayout {
    int bit_depth, color_type;
    bool interlaced, transparency;
    const char* name;
};

/// A 37×23 PNG of `layout` with random samples (a palette of up to 16 colours for
/// palette images; a tRNS chunk when asked), written by libpng.
std::vector<unsigned char> random_png(const PngLayout& layout, unsigned seed) {
    constexpr int width = 37, height = 23;
    std::mt19937 random(seed);
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, on_png_error, nullptr);
    png_infop info = png_create_info_struct(png);
    std::vector<unsigned char> out;
    png_color palette[16];
    for (png_color& c : palette) c = {png_byte(random()), png_byte(random()), png_byte(random())};
    png_byte alphas[16];
    for (png_byte& a : alphas) a = png_byte(random());
    png_color_16 transparent{};
    transparent.red = transparent.green = transparent.blue = transparent.gray = png_uint_16(3);
    png_set_write_fn(png, &out, append_png, nullptr);
    png_set_IHDR(png, info, width, height, layout.bit_depth, layout.color_type,
                 layout.interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    const int entries = std::min(16, 1 << layout.bit_depth);  // every index a packed sample can hold
    if (layout.color_type == PNG_COLOR_TYPE_PALETTE) png_set_PLTE(png, info, palette, entries);
    if (layout.transparency)
        png_set_tRNS(png, info, alphas, layout.color_type == PNG_COLOR_TYPE_PALETTE ? entries : 0, &transparent);
    png_write_info(png, info);
    const std::size_t row_bytes = png_get_rowbytes(png, info);
    std::vector<png_byte> image(row_bytes * height);
    if (layout.bit_depth < 8) {
        // Packed samples: any byte is a valid row (the palette has every index).
        for (png_byte& b : image) b = png_byte(random());
    } else if (layout.color_type == PNG_COLOR_TYPE_PALETTE) {
        for (png_byte& b : image) b = png_byte(random() % 16);
    } else {
        // A fifth of the pixels are tRNS's colour (3 in every colour channel).
        const int channels = png_get_channels(png, info), bytes = layout.bit_depth / 8;
        const int colours = layout.color_type & PNG_COLOR_MASK_COLOR ? 3 : 1;
        for (std::size_t at = 0; at < image.size(); at += std::size_t(channels * bytes)) {
            const bool keyed = random() % 5 == 0;
            for (int c = 0; c < channels; ++c) {
                const unsigned value = keyed && c < colours ? 3u : unsigned(random()) & (bytes == 2 ? 0xFFFFu : 0xFFu);
                png_byte* sample = &image[at + std::size_t(c * bytes)];
                if (bytes == 2) {
                    sample[0] = png_byte(value >> 8);  // PNG is big-endian
                    sample[1] = png_byte(value & 0xFF);
                } else {
                    sample[0] = png_byte(value);
                }
            }
        }
    }
    std::vector<png_bytep> rows(height);
    for (int y = 0; y < height; ++y) rows[std::size_t(y)] = image.data() + std::size_t(y) * row_bytes;
    png_write_image(png, rows.data());
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return out;
}

/// A 40×24 JPEG of random-ish smooth content in `space` (grey, RGB or CMYK), written by libjpeg.
std::vector<unsigned char> smooth_jpeg(J_COLOR_SPACE space, int components) {
    constexpr int width = 40, height = 24;
    jpeg_compress_struct info{};
    jpeg_error_mgr errors{};
    info.err = jpeg_std_error(&errors);
    jpeg_create_compress(&info);
    unsigned char* buffer = nullptr;
    unsigned long size = 0;
    jpeg_mem_dest(&info, &buffer, &size);
    info.image_width = width;
    info.image_height = height;
    info.input_components = components;
    info.in_color_space = space;
    jpeg_set_defaults(&info);
    jpeg_start_compress(&info, TRUE);
    std::vector<unsigned char> row(std::size_t(width) * std::size_t(components));
    while (info.next_scanline < info.image_height) {
        for (int x = 0; x < width; ++x)
            for (int c = 0; c < components; ++c)
                row[std::size_t(x * components + c)] =
                    (unsigned char)((x * 6 + int(info.next_scanline) * 9 + c * 50) & 0xFF);
        JSAMPROW r = row.data();
        jpeg_write_scanlines(&info, &r, 1);
    }
    jpeg_finish_compress(&info);
    jpeg_destroy_compress(&info);
    std::vector<unsigned char> out(buffer, buffer + size);
    std::free(buffer);
    return out;
}

struct CodeDifference {
    int worst = 0;
    double mean = 0.0;
};

CodeDifference difference(const TextureCodes& a, const TextureCodes& b) {
    CodeDifference d;
    for (std::size_t i = 0; i < a.data.size(); ++i) {
        const int e = std::abs(int(a.data[i]) - int(b.data[i]));
        d.worst = std::max(d.worst, e);
        d.mean += e;
    }
    d.mean /= double(std::max<std::size_t>(a.data.size(), 1));
    return d;
}

void expect_same_layout(const TextureCodes& a, const TextureCodes& b, const std::string& what) {
    EXPECT_EQ(a.width, b.width) << what;
    EXPECT_EQ(a.height, b.height) << what;
    EXPECT_EQ(a.bits, b.bits) << what;
    ASSERT_EQ(a.data.size(), b.data.size()) << what;
}

TEST(ImageDecode, EveryModelsPngDecodesToStbImagesCodes) {
    const auto pngs = model_images({".png"});
    ASSERT_GT(pngs.size(), 10u);
    for (const auto& path : pngs) {
        const auto bytes = bytes_of(path);
        ASSERT_STREQ(image_decoder_for(bytes), "libpng") << path;
        const TextureCodes ours = decode_image_codes(bytes, path.string());
        const TextureCodes stb = decode_image_codes_with_stb(bytes, path.string());
        expect_same_layout(ours, stb, path.string());
        EXPECT_EQ(difference(ours, stb).worst, 0) << path;
    }
}

TEST(ImageDecode, EveryPngLayoutDecodesToStbImagesCodes) {
    // Grey of 1, 2, 4, 8 and 16 bits, palettes of 1 to 8 bits, RGB and their alphas,
    // tRNS, and Adam7 interlacing: libpng's expansions must make what stb_image makes.
    const std::vector<PngLayout> layouts = {
        {1, PNG_COLOR_TYPE_GRAY, false, false, "grey 1"},
        {2, PNG_COLOR_TYPE_GRAY, false, false, "grey 2"},
        {4, PNG_COLOR_TYPE_GRAY, false, false, "grey 4"},
        {8, PNG_COLOR_TYPE_GRAY, false, true, "grey 8 tRNS"},
        {16, PNG_COLOR_TYPE_GRAY, false, true, "grey 16 tRNS"},
        {8, PNG_COLOR_TYPE_GRAY_ALPHA, false, false, "grey+a 8"},
        {16, PNG_COLOR_TYPE_GRAY_ALPHA, true, false, "grey+a 16 interlaced"},
        {1, PNG_COLOR_TYPE_PALETTE, false, false, "palette 1"},
        {4, PNG_COLOR_TYPE_PALETTE, false, true, "palette 4 tRNS"},
        {8, PNG_COLOR_TYPE_PALETTE, true, true, "palette 8 tRNS interlaced"},
        {8, PNG_COLOR_TYPE_RGB, false, true, "rgb 8 tRNS"},
        {16, PNG_COLOR_TYPE_RGB, false, false, "rgb 16"},
        {16, PNG_COLOR_TYPE_RGB, false, true, "rgb 16 tRNS"},
        {8, PNG_COLOR_TYPE_RGB, true, false, "rgb 8 interlaced"},
        {8, PNG_COLOR_TYPE_RGBA, false, false, "rgba 8"},
        {16, PNG_COLOR_TYPE_RGBA, true, false, "rgba 16 interlaced"},
    };
    unsigned seed = 1;
    for (const PngLayout& layout : layouts) {
        const auto bytes = random_png(layout, seed++);
        const TextureCodes ours = decode_image_codes(bytes, layout.name);
        const TextureCodes stb = decode_image_codes_with_stb(bytes, layout.name);
        expect_same_layout(ours, stb, layout.name);
        EXPECT_EQ(ours.bits, layout.bit_depth == 16 ? 16 : 8) << layout.name;
        EXPECT_EQ(difference(ours, stb).worst, 0) << layout.name;
    }
}

TEST(ImageDecode, EveryModelsJpegIsWithinTheStatedToleranceOfStbImage) {
    // Two JPEG decoders may round the inverse DCT, the chroma upsampling and the colour
    // conversion differently: docs/performance.md states the tolerance, 3 codes in any
    // channel and a mean under 0.1 (every shared model's JPEG: worst 1-3, mean 0.000-0.041).
    const auto jpegs = model_images({".jpg", ".jpeg"});
    ASSERT_GE(jpegs.size(), 5u);
    for (const auto& path : jpegs) {
        const auto bytes = bytes_of(path);
        ASSERT_STREQ(image_decoder_for(bytes), "libjpeg-turbo") << path;
        const TextureCodes ours = decode_image_codes(bytes, path.string());
        const TextureCodes stb = decode_image_codes_with_stb(bytes, path.string());
        expect_same_layout(ours, stb, path.string());
        const CodeDifference d = difference(ours, stb);
        std::printf("%s: libjpeg-turbo against stb_image, worst %d codes, mean %.3f\n", path.filename().c_str(),
                    d.worst, d.mean);
        EXPECT_LE(d.worst, 3) << path;
        EXPECT_LT(d.mean, 0.1) << path;
        for (std::size_t i = 3; i < ours.data.size(); i += 4) ASSERT_EQ(ours.data[i], 255) << path;
    }
}

TEST(ImageDecode, GreyJpegsAreLibjpegsAndCmykOnesStbImages) {
    const auto grey = smooth_jpeg(JCS_GRAYSCALE, 1);
    const TextureCodes ours = decode_image_codes(grey, "grey");
    const TextureCodes stb = decode_image_codes_with_stb(grey, "grey");
    expect_same_layout(ours, stb, "grey");
    EXPECT_LE(difference(ours, stb).worst, 3);
    for (std::size_t i = 0; i < ours.data.size(); i += 4) {
        ASSERT_EQ(ours.data[i], ours.data[i + 1]);
        ASSERT_EQ(ours.data[i], ours.data[i + 2]);
    }
    // libjpeg does not convert CMYK to RGB; stb_image does, and reads it.
    const auto cmyk = smooth_jpeg(JCS_CMYK, 4);
    const TextureCodes c = decode_image_codes(cmyk, "cmyk");
    const TextureCodes c_stb = decode_image_codes_with_stb(cmyk, "cmyk");
    expect_same_layout(c, c_stb, "cmyk");
    EXPECT_EQ(difference(c, c_stb).worst, 0);
}

TEST(ImageDecode, DamagedHelmetRendersWithinTheToleranceOfItsTexturesDecodedByStbImage) {
    // The render with libjpeg-turbo's texels against the same render with stb_image's,
    // under the classic and the glTF BRDF: the stated tolerance of every output whose
    // scene has JPEG textures (docs/performance.md).
    LoadOptions options;
    options.defer_textures = true;
    Scene ours = load_gltf(test::models_dir() / "DamagedHelmet/glTF/DamagedHelmet.gltf", options);
    Scene stb = ours;
    decode_textures(ours, {}, 2);
    for (const Scene::PendingTexture& p : stb.pending_textures) {
        auto codes = std::make_shared<const TextureCodes>(
            decode_image_codes_with_stb(stb.encoded_images[std::size_t(p.image)], p.what));
        Texture& t = stb.textures[std::size_t(p.texture)];
        t = Texture::from_codes(t.name, codes, p.srgb, t.sampler);
    }
    stb.pending_textures.clear();
    for (const char* brdf : {"classic", "gltf"}) {
        const Config config =
            parse_config(std::string("image: {width: 480, height: 270}\nshading: {brdf: ") + brdf + "}\n", "test.yaml");
        RenderPlan plan = make_plan(ours, config);
        plan.threads = 2;
        const ImageError e = compare_images(render(ours, plan).beauty, render(stb, plan).beauty);
        std::printf("DamagedHelmet (%s): libjpeg-turbo's textures against stb_image's: PSNR %.1f dB, worst %.4f\n",
                    brdf, e.psnr, e.max_abs);
        EXPECT_GT(e.psnr, 70.0) << brdf;
        EXPECT_LT(e.max_abs, 0.01) << brdf;
    }
}

TEST(ImageDecode, AMaterialsMapsReadAtTheSamePlacesShareOneMipArray) {
    // DamagedHelmet's five maps (one uv set, 2048², one sampler; an opaque material): one
    // mip array of the channels the mapping reads, base RGB, metallic-roughness G and B,
    // normal RGB, occlusion R, emissive RGB, in three 64-bit words a texel.
    const Scene scene = load_gltf(test::models_dir() / "DamagedHelmet/glTF/DamagedHelmet.gltf");
    ASSERT_EQ(scene.textures.size(), 5u);
    const GltfMaterialInputs& in = *scene.materials.at(0).gltf;
    const auto kept = [&](MapSlot slot) {
        const Texture& t = scene.textures[std::size_t(in.map(slot).texture)];
        EXPECT_EQ(t.mip_store, scene.textures[0].mip_store);
        EXPECT_EQ(t.texel_pitch, 12);
        unsigned channels = 0;
        for (int c = 0; c < 4; ++c) channels |= unsigned(t.channel_code[std::size_t(c)] >= 0) << c;
        return channels;
    };
    EXPECT_EQ(kept(MapSlot::base_color), 0b0111u);
    EXPECT_EQ(kept(MapSlot::metallic_roughness), 0b0110u);
    EXPECT_EQ(kept(MapSlot::normal), 0b0111u);
    EXPECT_EQ(kept(MapSlot::occlusion), 0b0001u);
    EXPECT_EQ(kept(MapSlot::emissive), 0b0111u);
}

std::string decode_error(const std::vector<unsigned char>& bytes) {
    try {
        decode_image_codes(bytes, "images[0] ('x')");
    } catch (const InputError& e) {
        return e.what();
    }
    return "(decoded)";
}

TEST(ImageDecode, AFileCutShortIsAnErrorNamingTheImage) {
    auto png = random_png({8, PNG_COLOR_TYPE_RGB, false, false, "rgb"}, 7);
    png.resize(png.size() / 2);
    const std::string png_error = decode_error(png);
    EXPECT_NE(png_error.find("images[0] ('x') could not be decoded: the PNG is damaged"), std::string::npos)
        << png_error;
    auto jpeg = bytes_of(test::models_dir() / "DamagedHelmet/glTF/Default_albedo.jpg");
    jpeg.resize(jpeg.size() / 2);
    const std::string jpeg_error = decode_error(jpeg);
    EXPECT_NE(jpeg_error.find("images[0] ('x') could not be decoded: the JPEG's data ends before its last row"),
              std::string::npos)
        << jpeg_error;
    const std::string header_only = decode_error({0xFF, 0xD8, 0xFF, 0xE0, 0, 16});
    EXPECT_NE(header_only.find("the JPEG is damaged"), std::string::npos) << header_only;
    const std::string unknown = decode_error({'n', 'o', 't', ' ', 'a', 'n', ' ', 'i', 'm', 'a', 'g', 'e'});
    EXPECT_NE(unknown.find("shade reads PNG, JPEG"), std::string::npos) << unknown;
}

}  // namespace
}  // namespace shade
