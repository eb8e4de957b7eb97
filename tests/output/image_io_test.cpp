// Files: EXR layers, metadata and the half-float rule; display images' bit
// depths, tags and atomic writing.
#include "core/output/image_io.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <memory>
#include <regex>
#include <set>

#include "core/output/colour.h"
#include "core/output/png_file.h"
#include "core/util/error.h"
#include "tests/test_util.h"

namespace shade {
namespace {

const std::filesystem::path box = test::models_dir() / "Box" / "glTF" / "Box.gltf";

/// `shade render` of the Box at 64×48 into dir/a.exr, opened (null when either failed).
std::unique_ptr<OIIO::ImageInput> rendered_box_exr(const test::TempDir& dir) {
    const auto r = test::run(test::shade_command("render " + test::quote(box) + " --width 64 --height 48 -q -o " +
                                                 test::quote(dir / "a.exr")));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return r.exit_code == 0 ? OIIO::ImageInput::open((dir / "a.exr").string()) : nullptr;
}

TEST(ImageIo, ExrFromARenderCarriesMetadataReadableByOiioAndExrheader) {
    test::TempDir dir;
    auto in = rendered_box_exr(dir);
    ASSERT_TRUE(in);
    const OIIO::ImageSpec& spec = in->spec();
    EXPECT_EQ(spec.get_string_attribute("shade:version"), SHADE_VERSION);
    EXPECT_EQ(spec.get_string_attribute("shade:scene"), box.string());
    EXPECT_NE(spec.get_string_attribute("shade:config").find("\"shading\""), std::string::npos);
    EXPECT_NE(spec.get_string_attribute("shade:features").find("directional_lights"), std::string::npos);
    EXPECT_EQ(spec.get_string_attribute("shade:inputs_hash").size(), 16u);
    EXPECT_EQ(spec.get_string_attribute("shade:inputs"), "[\"Box.gltf\",\"Box0.bin\"]");  // every file the loader read
    // No times and no thread count: the same inputs give the same bytes.
    EXPECT_TRUE(spec.get_string_attribute("shade:render_time_ms").empty());
    EXPECT_EQ(spec.get_string_attribute("shade:config").find("\"threads\""), std::string::npos);
    EXPECT_NE(spec.get_string_attribute("shade:colorspace").find("lin_rec709"), std::string::npos);
    EXPECT_EQ(spec.get_string_attribute("compression"), "zip");
    EXPECT_EQ(spec.format, OIIO::TypeDesc::FLOAT);
    const auto header = test::run("exrheader " + test::quote(dir / "a.exr"));
    ASSERT_EQ(header.exit_code, 0) << header.output;
    EXPECT_NE(header.output.find("shade:version"), std::string::npos) << header.output;
    EXPECT_NE(header.output.find("shade:config"), std::string::npos);
}

// docs/colour.md's list of EXR metadata ("metadata: `shade:version`, ...") is what a
// render writes: every key it names, and no shade: key it leaves out.
TEST(ImageIo, TheDocsListOfExrMetadataIsExactlyTheShadeKeysARenderWrites) {
    std::ifstream readme(test::source_dir() / "docs" / "colour.md");
    const std::string text((std::istreambuf_iterator<char>(readme)), std::istreambuf_iterator<char>());
    const std::size_t from = text.find("with\nmetadata: ");
    ASSERT_NE(from, std::string::npos) << "docs/colour.md's EXR metadata sentence moved";
    const std::string sentence = text.substr(from, text.find("(`exrheader", from) - from);
    std::set<std::string> listed;
    const std::regex key("`(shade:[a-z_]+)`");
    for (auto m = std::sregex_iterator(sentence.begin(), sentence.end(), key); m != std::sregex_iterator(); ++m)
        listed.insert((*m)[1]);
    EXPECT_GE(listed.size(), 5u) << sentence;

    test::TempDir dir;
    auto in = rendered_box_exr(dir);
    ASSERT_TRUE(in);
    std::set<std::string> written;
    for (const OIIO::ParamValue& p : in->spec().extra_attribs) {
        const std::string name = p.name().string();
        if (name.rfind("shade:", 0) == 0) written.insert(name);
    }
    EXPECT_EQ(listed, written);
}

TEST(ImageIo, HalfOutputClampsBeyond65504AndSaysSo) {
    test::TempDir dir;
    Image image(4, 1, glm::vec4(1e6f, 70000.0f, 1.0f, 1.0f));
    image.pixels[1] = glm::vec4(-1e6f, 0.5f, std::numeric_limits<float>::infinity(), 1.0f);
    ExrReport report;
    commit(write_exr(dir / "h.exr", image, {}, {}, {true, "piz"}, &report));
    EXPECT_EQ(report.clamped_to_half, 3u * 2 + 1);  // 1e6 and 70000 in three pixels, −1e6 in one; inf is not finite
    const Image back = read_image(dir / "h.exr");
    EXPECT_EQ(back.pixels[0].r, 65504.0f);
    EXPECT_EQ(back.pixels[0].g, 65504.0f);
    EXPECT_EQ(back.pixels[1].r, -65504.0f);
    EXPECT_TRUE(std::isinf(back.pixels[1].b));  // an inf in the input stays inf
    auto in = OIIO::ImageInput::open((dir / "h.exr").string());
    EXPECT_EQ(in->spec().format, OIIO::TypeDesc::HALF);
    EXPECT_EQ(in->spec().get_string_attribute("compression"), "piz");
}

TEST(ImageIo, HalfRenderOfAMillionWarnsWithTheCount) {
    test::TempDir dir;
    const auto config = dir.write("bright.yaml",
                                  "image: {width: 16, height: 16, background: [0, 0, 0, 1]}\n"
                                  "materials: {Red: {emission: [1000000, 0, 0]}}\n");
    const auto r = test::run(test::shade_command("render " + test::quote(box) + " -c " + test::quote(config) +
                                                 " --half -o " + test::quote(dir / "b.exr")));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("values beyond half's range were clamped to ±65504"), std::string::npos) << r.output;
    const Image back = read_image(dir / "b.exr");
    float top = 0.0f;
    for (const glm::vec4& p : back.pixels) top = std::max(top, p.r);
    EXPECT_EQ(top, 65504.0f);
}

TEST(ImageIo, AovLayersAreNamedChannels) {
    test::TempDir dir;
    const auto r = test::run(test::shade_command("render " + test::quote(box) +
                                                 " --width 32 --height 32 -q --aov diffuse,depth,normal -o " +
                                                 test::quote(dir / "a.exr")));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    auto in = OIIO::ImageInput::open((dir / "a.exr").string());
    ASSERT_TRUE(in);
    std::vector<std::string> names(in->spec().channelnames.begin(), in->spec().channelnames.end());
    for (const char* want :
         {"R", "G", "B", "A", "diffuse.R", "diffuse.G", "diffuse.B", "depth.Z", "normal.X", "normal.Y", "normal.Z"}) {
        EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
    }
}

TEST(ImageIo, SixteenBitPngAndTiff) {
    test::TempDir dir;
    Image ramp(256, 1);
    for (int i = 0; i < 256; ++i) ramp.pixels[std::size_t(i)] = glm::vec4(glm::vec3(float(i) / 255.0f), 1.0f);
    DisplaySettings s;
    s.transform.parse("none");
    const DisplayPipeline pipeline(s);
    for (const char* name : {"r.png", "r.tif"}) {
        commit(write_display(dir / name, ramp, pipeline, {16, false}));
        const DisplayFile f = read_display(dir / name);
        EXPECT_EQ(f.bits, 16) << name;
        EXPECT_EQ(f.codes[4 * 255], 65535);
        EXPECT_EQ(f.codes[4 * 128], std::uint16_t(std::lround(128.0 / 255.0 * 65535.0)));
    }
    commit(write_display(dir / "r.jpg", ramp, pipeline, {8, false}));
    EXPECT_EQ(read_display(dir / "r.jpg").channels, 3);
}

TEST(ImageIo, TiffOfManyRowsReadsBackWhole) {
    // OpenImageIO's TIFF writer, given an in-memory proxy, left out the directory
    // (no ImageLength): only one-row images read back. Every row is checked here.
    test::TempDir dir;
    Image image(97, 61);
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x)
            image.at(x, y) = glm::vec4(float(x) / 96.0f, float(y) / 60.0f, 0.5f, 1.0f);
    }
    DisplaySettings s;
    s.transform.parse("none");
    commit(write_display(dir / "m.tif", image, DisplayPipeline(s), {16, false}));
    ASSERT_TRUE(image_reads_whole(dir / "m.tif"));
    const DisplayFile f = read_display(dir / "m.tif");
    ASSERT_EQ(f.width, 97);
    ASSERT_EQ(f.height, 61);
    EXPECT_EQ(f.codes[(std::size_t(60) * 97 + 96) * 4 + 0], 65535);
    EXPECT_EQ(f.codes[(std::size_t(60) * 97 + 96) * 4 + 1], 65535);
    EXPECT_EQ(f.codes[(std::size_t(30) * 97 + 0) * 4 + 1], std::uint16_t(std::lround(0.5 * 65535.0)));
}

TEST(ImageIo, PremultipliedPixelsAreStraightInDisplayFiles) {
    test::TempDir dir;
    Image image(1, 1, glm::vec4(0.25f, 0.25f, 0.25f, 0.5f));  // premultiplied 0.5 grey at half coverage
    DisplaySettings s;
    s.transform.parse("none");
    commit(write_display(dir / "p.png", image, DisplayPipeline(s), {8, false}));
    const DisplayFile f = read_display(dir / "p.png");
    EXPECT_EQ(f.codes[0], 128);
    EXPECT_EQ(f.codes[3], 128);
}

TEST(ImageIo, TransparentRenderPngIsTheExrColourOverAlphaEncodedOnce) {
    // Colour is divided by alpha exactly once (shade does it; OIIO is told the data is
    // straight), at every partly covered pixel of an antialiased edge.
    test::TempDir dir;
    const std::filesystem::path duck = test::models_dir() / "Duck" / "glTF-Binary" / "Duck.glb";
    std::ofstream(dir / "c.yaml") << "image: {width: 160, height: 120, samples: 4, background: [0, 0, 0, 0]}\n";
    const auto r = test::run(test::shade_command("render " + test::quote(duck) + " -c " + test::quote(dir / "c.yaml") +
                                                 " -q --no-dither -o " + test::quote(dir / "d.exr") + " --display " +
                                                 test::quote(dir / "d.png")));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Image exr = read_image(dir / "d.exr");
    const DisplayFile png = read_display(dir / "d.png");
    ASSERT_EQ(png.channels, 4);
    int edges = 0, worst = 0;
    for (std::size_t i = 0; i < exr.pixels.size(); ++i) {
        const glm::vec4 p = exr.pixels[i];
        if (!(p.a > 0.0f && p.a < 1.0f)) continue;
        ++edges;
        for (int c = 0; c < 3; ++c) {
            const float straight = std::clamp(p[c] / p.a, 0.0f, 1.0f);
            const int expected = int(std::lround(srgb_encode(double(straight)) * 255.0));
            worst = std::max(worst, std::abs(int(png.codes[i * 4 + std::size_t(c)]) - expected));
        }
        EXPECT_EQ(png.codes[i * 4 + 3], std::lround(p.a * 255.0f));
    }
    EXPECT_GT(edges, 50);
    EXPECT_LE(worst, 1);
}

TEST(ImageIo, OpaqueRenderPngAlphaIs255EverywhereWithDither) {
    // The default 8-bit dither touches colour only: coverage is no gradient to hide.
    test::TempDir dir;
    const auto r = test::run(test::shade_command("render " + test::quote(box) +
                                                 " --width 96 --height 64 -q --display " + test::quote(dir / "b.png")));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const DisplayFile png = read_display(dir / "b.png");
    ASSERT_EQ(png.channels, 4);
    for (std::size_t i = 3; i < png.codes.size(); i += 4) ASSERT_EQ(png.codes[i], 255) << "pixel " << i / 4;
}

TEST(ImageIo, NoTemporaryFileIsLeftWhenWritingFails) {
    test::TempDir dir;
    Image image(2, 2);
    DisplaySettings s;
    const DisplayPipeline pipeline(s);
    EXPECT_THROW(write_display(dir / "x.unknownformat", image, pipeline, {8, false}), RuntimeFailure);
    EXPECT_TRUE(dir.empty_except(""));
}

}  // namespace
}  // namespace shade

namespace shade {
namespace {

TEST(ImageIo, PngCompressionChangesTheSizeAndTimeNotTheCodes) {
    test::TempDir dir;
    Image image(257, 129);
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x)
            image.at(x, y) = glm::vec4(float(x) / 256.0f, float(y % 7) / 6.0f, 0.25f, 1.0f);
    }
    DisplaySettings s;
    s.transform.parse("srgb");
    const DisplayPipeline pipeline(s);
    std::vector<DisplayFile> files;
    for (int compression : {png_fast, 1, 6, 9}) {
        const std::string name = "c" + std::to_string(compression) + ".png";
        commit(write_display(dir / name, image, pipeline, {8, true, compression}));
        files.push_back(read_display(dir / name));
        EXPECT_EQ(files.back().codes, files.front().codes) << name;
        EXPECT_EQ(files.back().colorspace, "sRGB") << name;
    }
    EXPECT_LT(std::filesystem::file_size(dir / "c9.png"), std::filesystem::file_size(dir / "c1.png"));
}

TEST(ImageIo, FastPngIsTheSameBytesOnAnyThreadCountAndDecodesToItsCodes) {
    // Bands of rows deflated in parallel and joined into one zlib stream: every layout
    // (8 and 16 bits, RGB and RGBA, one band and many, a last band cut short, one
    // column, one pixel) decodes through libpng, which checks the stream's adler32,
    // to the codes written, and the bytes do not depend on the threads.
    test::TempDir dir;
    struct Layout {
        int width, height, channels, bits;
    };
    for (const Layout l : {Layout{1920, 301, 4, 8}, Layout{300, 997, 3, 16}, Layout{1, 1, 4, 8}, Layout{1, 700, 3, 8},
                           Layout{64, 64, 4, 16}}) {
        const std::uint32_t top = l.bits == 16 ? 65535u : 255u;
        std::vector<std::uint16_t> codes(std::size_t(l.width) * std::size_t(l.height) * std::size_t(l.channels));
        for (std::size_t i = 0; i < codes.size(); ++i)  // noise and flat runs, as a dithered render has
            codes[i] = std::uint16_t(i % 5000 < 2500 ? (std::uint32_t(i) * 2654435761u >> 7) % (top + 1) : top / 3);
        const std::string one =
            encode_png("t.png", l.width, l.height, l.channels, l.bits, codes.data(), {}, png_fast, 1);
        for (int threads : {2, 5})
            EXPECT_EQ(encode_png("t.png", l.width, l.height, l.channels, l.bits, codes.data(), {}, png_fast, threads),
                      one)
                << l.width << "x" << l.height << " on " << threads;
        const auto path = dir.write("t.png", one);
        const PngCodes back = read_png(path);
        EXPECT_EQ(back.width, l.width);
        EXPECT_EQ(back.channels, l.channels);
        EXPECT_EQ(back.bits, l.bits);
        EXPECT_EQ(back.codes, codes) << l.width << "x" << l.height;
    }
}

TEST(ImageIo, PngCompressionIsFastOrALevelFromOneToNine) {
    test::TempDir dir;
    const std::string scene = test::quote(box);
    for (const char* bad : {"0", "10", "best", ""}) {
        const auto r = test::run(test::shade_command("render -q " + scene + " --width 8 --height 8 --display " +
                                                     test::quote(dir / "a.png") + " --png-compression '" + bad + "'"));
        EXPECT_EQ(r.exit_code, 2) << bad;
        EXPECT_NE(r.output.find("--png-compression: output.png_compression: expected a PNG compression (fast, or a "
                                "zlib level 1 to 9), got '" +
                                std::string(bad) + "'"),
                  std::string::npos)
            << r.output;
    }
    const auto config = dir.write("c.yaml", "output: {png_compression: 12}\n");
    const auto r = test::run(test::shade_command("render -q " + scene + " -c " + test::quote(config) + " --display " +
                                                 test::quote(dir / "a.png")));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("expected a PNG compression (fast, or a zlib level 1 to 9), got '12'"), std::string::npos)
        << r.output;
    const auto ok = dir.write("ok.yaml", "output: {png_compression: 9}\nimage: {width: 8, height: 8}\n");
    EXPECT_EQ(test::run(test::shade_command("render -q " + scene + " -c " + test::quote(ok) + " --display " +
                                            test::quote(dir / "b.png")))
                  .exit_code,
              0);
}

}  // namespace
}  // namespace shade
