#include "core/colour.h"

#include <gtest/gtest.h>

namespace shade {
namespace {

TEST(Colour, SrgbPiecewiseConstants) {
    EXPECT_DOUBLE_EQ(srgb_encode(0.0), 0.0);
    EXPECT_NEAR(srgb_encode(1.0), 1.0, 1e-15);
    EXPECT_DOUBLE_EQ(srgb_encode(0.0031308), 12.92 * 0.0031308);
    EXPECT_NEAR(srgb_encode(0.5), 1.055 * std::pow(0.5, 1 / 2.4) - 0.055, 1e-15);
    EXPECT_DOUBLE_EQ(srgb_decode(0.04045), 0.04045 / 12.92);
}

TEST(Colour, SrgbRoundTrip) {
    for (int i = 0; i <= 1000; ++i) {
        const double v = i / 1000.0;
        EXPECT_NEAR(srgb_decode(srgb_encode(v)), v, 1e-12);
    }
}

TEST(Colour, TransformNames) {
    DisplayTransform t;
    EXPECT_TRUE(t.parse("gamma:2.4"));
    EXPECT_EQ(t.kind, TransformKind::gamma);
    EXPECT_FLOAT_EQ(t.apply(0.5f), std::pow(0.5f, 1.0f / 2.4f));
    EXPECT_EQ(t.name(), "gamma:2.4");
    EXPECT_FALSE(t.parse("gamma:-1"));
    EXPECT_FALSE(t.parse("gamma:"));
    EXPECT_FALSE(t.parse("rec709"));
    EXPECT_TRUE(t.parse("none"));
    EXPECT_EQ(t.apply(2.0f), 1.0f);
    EXPECT_EQ(t.apply(std::nanf("")), 0.0f);
}

}  // namespace
}  // namespace shade
