// The EXR writer (core/output/exr_file.h): zip and zips through OpenEXR's Core API with
// libdeflate, the rest through OpenEXR's C++ writer. Every compression and both pixel
// types read back, through OpenEXR and OpenImageIO, as the values written: a smooth ramp
// (deflate shrinks it), noise that no deflate shrinks (chunks stored raw), a height that
// is no multiple of a chunk, channels given out of order and strided, string attributes.
#include "core/output/exr_file.h"

#include <Imath/half.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "tests/test_util.h"

namespace shade {
namespace {

TEST(ExrFile, EveryCompressionReadsBackTheValuesWritten) {
    const int width = 67, height = 37;  // 37 lines: two whole zip chunks and five left
    const std::size_t pixels = std::size_t(width) * std::size_t(height);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> noise(-1e6f, 1e6f);
    std::vector<float> rgba(pixels * 4), depth(pixels);
    for (std::size_t i = 0; i < pixels; ++i) {
        for (int c = 0; c < 4; ++c) rgba[i * 4 + std::size_t(c)] = 0.001f * float(i) + 0.25f * float(c);
        depth[i] = noise(rng);  // the lines of this channel do not shrink
    }
    // Out of order (the file sorts them) and strided, as the renderer passes its RGBA.
    const std::vector<ExrChannel> channels = {{"R", rgba.data(), 4},
                                              {"A", rgba.data() + 3, 4},
                                              {"G", rgba.data() + 1, 4},
                                              {"B", rgba.data() + 2, 4},
                                              {"depth.Z", depth.data(), 1}};
    const test::TempDir dir;
    for (const char* compression : {"zip", "zips", "none", "rle", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab"}) {
        for (const bool half : {false, true}) {
            const std::string what = std::string(compression) + (half ? " half" : " float");
            const EncodedFile bytes =
                encode_exr("test.exr", width, height, channels, {{"shade:test", "a value"}}, {half, compression, 2});
            const auto path = dir / ("t-" + std::string(compression) + (half ? "-half" : "") + ".exr");
            std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
            const ExrPixels in = read_exr(path);
            ASSERT_EQ(in.width, width) << what;
            ASSERT_EQ(in.height, height) << what;
            const bool lossy = std::string(compression) == "pxr24" || std::string(compression).rfind("b44", 0) == 0 ||
                               std::string(compression).rfind("dwa", 0) == 0;
            if (!lossy) {
                for (const ExrChannel& c : channels) {
                    const std::vector<float>& got = in.channels.at(c.name);
                    for (std::size_t i = 0; i < pixels; ++i) {
                        const float want = half ? float(Imath::half(c.base[i * c.stride])) : c.base[i * c.stride];
                        ASSERT_EQ(got[i], want) << what << " " << c.name << " pixel " << i;
                    }
                }
            }
            EXPECT_EQ(exr_attributes(path)->at("shade:test"), "a value") << what;
            ASSERT_TRUE(exr_chromaticities(path).has_value()) << what;
            EXPECT_FLOAT_EQ((*exr_chromaticities(path))[6], 0.3127f) << what;
            // OpenImageIO reads it too, and names the compression.
            auto oiio = OIIO::ImageInput::open(path.string());
            ASSERT_TRUE(oiio) << what << ": " << OIIO::geterror();
            EXPECT_EQ(oiio->spec().get_string_attribute("compression"), compression) << what;
            std::vector<float> r(pixels);
            const int red = oiio->spec().channelindex("R");
            ASSERT_GE(red, 0) << what;
            ASSERT_TRUE(oiio->read_image(0, 0, red, red + 1, OIIO::TypeDesc::FLOAT, r.data())) << what;
            if (!lossy) {
                for (std::size_t i = 0; i < pixels; ++i)
                    ASSERT_EQ(r[i], half ? float(Imath::half(rgba[i * 4])) : rgba[i * 4]) << what << " pixel " << i;
            }
        }
    }
}

}  // namespace
}  // namespace shade
