// Each metric against values computed by hand on tiny images.
#include "core/output/metrics.h"

#include <cmath>

#include <gtest/gtest.h>

namespace shade {
namespace {

Image grey(int w, int h, float v) { return Image(w, h, glm::vec4(v, v, v, 1.0f)); }

TEST(Metrics, RmsePsnrMaxMeanOnTwoPixels) {
    Image a(2, 1), b(2, 1);
    a.pixels = {glm::vec4(0.5f, 0.5f, 0.5f, 1), glm::vec4(0.25f, 0.25f, 0.25f, 1)};
    b.pixels = {glm::vec4(0.5f, 0.5f, 0.5f, 1), glm::vec4(0.75f, 0.25f, 0.25f, 1)};
    // One value of six differs, by 0.5: RMSE = sqrt(0.25/6), mean abs = 0.5/6.
    const ImageError e = compare_images(a, b, 0.1);
    EXPECT_NEAR(e.rmse, std::sqrt(0.25 / 6.0), 1e-12);
    EXPECT_NEAR(e.psnr, 20.0 * std::log10(1.0 / std::sqrt(0.25 / 6.0)), 1e-9);
    EXPECT_DOUBLE_EQ(e.max_abs, 0.5);
    EXPECT_NEAR(e.mean_abs, 0.5 / 6.0, 1e-12);
    EXPECT_NEAR(e.over_threshold, 1.0 / 6.0, 1e-12);
}

TEST(Metrics, IdenticalImages) {
    const Image a = grey(16, 16, 0.3f);
    const ImageError e = compare_images(a, a);
    EXPECT_EQ(e.rmse, 0.0);
    EXPECT_TRUE(std::isinf(e.psnr));
    EXPECT_EQ(e.max_abs, 0.0);
    EXPECT_NEAR(e.ssim, 1.0, 1e-12);
}

TEST(Metrics, SsimOfConstantImagesIsTheLuminanceTerm) {
    // Constant images: variances and covariance are 0, so SSIM = (2μaμb + C1)/(μa² + μb² + C1).
    const Image a = grey(16, 16, 0.2f), b = grey(16, 16, 0.4f);
    const double c1 = 1e-4, ma = double(0.2f), mb = double(0.4f);
    EXPECT_NEAR(ssim(a, b), (2 * ma * mb + c1) / (ma * ma + mb * mb + c1), 1e-9);
    // Windowless (too small) images take the same formula over the whole image.
    EXPECT_NEAR(ssim(grey(3, 3, 0.2f), grey(3, 3, 0.4f)), (2 * ma * mb + c1) / (ma * ma + mb * mb + c1), 1e-9);
}

TEST(Metrics, SsimDropsForStructureChange) {
    Image a(16, 16), b(16, 16);
    for (int y = 0; y < 16; ++y) {
        for (int x = 0; x < 16; ++x) {
            const float v = (x + y) % 2 ? 1.0f : 0.0f;
            a.at(x, y) = glm::vec4(v, v, v, 1);
            b.at(x, y) = glm::vec4(1 - v, 1 - v, 1 - v, 1);  // inverted checker: same means, negative covariance
        }
    }
    EXPECT_LT(ssim(a, b), 0.0);
    EXPECT_NEAR(ssim(a, a), 1.0, 1e-12);
}

TEST(Metrics, DifferentSizesAreRejected) { EXPECT_THROW(rmse(grey(2, 2, 0), grey(3, 2, 0)), std::invalid_argument); }

TEST(Metrics, DisplaySpaceAndSignedDifference) {
    DisplaySettings s;
    s.transform.parse("gamma:2");
    const Image d = to_display(grey(1, 1, 0.25f), DisplayPipeline(s));
    EXPECT_NEAR(d.pixels[0].r, 0.5f, 1e-6f);
    const std::vector<float> diff = signed_luma_difference(grey(1, 1, 0.25f), grey(1, 1, 0.5f));
    EXPECT_NEAR(diff[0], -0.25f, 1e-6f);
}

}  // namespace
}  // namespace shade
