#include "core/output/chart.h"

#include <cmath>

#include <gtest/gtest.h>

namespace shade {
namespace {

TEST(Chart, RampsAreLinearAndPerceptuallyEven) {
    const Image c = make_gamma_chart(101, 40, 11);
    // Row bands of 10: even code steps (v^2.2), then the same stepped, linear stepped, linear.
    EXPECT_NEAR(c.at(50, 5).r, std::pow(0.5, 2.2), 1e-6);
    EXPECT_NEAR(c.at(50, 35).r, 0.5, 1e-6);
    EXPECT_NEAR(c.at(50, 25).r, 0.5, 1e-6);  // step 5 of 0..10
    EXPECT_NEAR(c.at(50, 15).r, std::pow(0.5, 2.2), 1e-6);
    EXPECT_NEAR(c.at(55, 25).r, 0.6, 1e-6);  // t = 0.55 is in step 6
    EXPECT_EQ(c.at(0, 0).r, 0.0f);
    EXPECT_EQ(c.at(100, 39).r, 1.0f);
    EXPECT_EQ(c.at(100, 15).r, 1.0f);
}

}  // namespace
}  // namespace shade
