// A tile's weight planes in SIMD lanes (core/render/planes_simd.h) against their scalar
// reference: bit-identical floats on every SIMD target this machine runs, for tiny,
// large and sliver triangles, near and far (1/w from 1e-6 to 1e3), anywhere in the image.
#include "core/render/planes_simd.h"

#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/render/shading_simd.h"

namespace shade {
namespace {

TEST(PlanesSimd, PlanesAreTheScalarOnesBitForBitOnEveryTarget) {
    std::mt19937 rng(23);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    constexpr std::size_t count = 1001;  // not a multiple of any lane count
    std::vector<double> fx[3], fy[3], inv_w[3];
    for (int k = 0; k < 3; ++k) fx[k].resize(count + 16), fy[k].resize(count + 16), inv_w[k].resize(count + 16);
    for (std::size_t i = 0; i < count; ++i) {
        const double x = unit(rng) * 1920.0, y = unit(rng) * 1080.0;
        const double size = i % 3 == 0 ? 0.3 : i % 3 == 1 ? 20.0 : 3000.0;
        for (int k = 0; k < 3; ++k) {
            fx[k][i] = x + (unit(rng) - 0.5) * size;
            fy[k][i] = y + (i % 7 == 0 ? 1e-9 * k : (unit(rng) - 0.5) * size);  // some slivers
            inv_w[k][i] = std::pow(10.0, -6.0 + 9.0 * unit(rng));
        }
    }
    const PlaneCorners corners{{fx[0].data(), fx[1].data(), fx[2].data()},
                               {fy[0].data(), fy[1].data(), fy[2].data()},
                               {inv_w[0].data(), inv_w[1].data(), inv_w[2].data()}};
    std::vector<float> expected[9], got[9];
    for (auto& e : expected) e.assign(count + 16, 0.0f);
    const auto rows = [](std::vector<float>(&p)[9], int first) {
        return std::array<float*, 3>{p[first].data(), p[first + 1].data(), p[first + 2].data()};
    };
    const auto ea = rows(expected, 0), eb = rows(expected, 3), ec = rows(expected, 6);
    triangle_planes_scalar(corners, count, 1216, 640, {ea[0], ea[1], ea[2]}, {eb[0], eb[1], eb[2]},
                           {ec[0], ec[1], ec[2]});
    for (std::int64_t target : simd_targets_available()) {
        use_simd_target(target);
        for (auto& g : got) g.assign(count + 16, -1.0f);
        const auto ga = rows(got, 0), gb = rows(got, 3), gc = rows(got, 6);
        triangle_planes(corners, count, 1216, 640, {ga[0], ga[1], ga[2]}, {gb[0], gb[1], gb[2]}, {gc[0], gc[1], gc[2]});
        for (int p = 0; p < 9; ++p) {
            for (std::size_t i = 0; i < count; ++i)
                ASSERT_EQ(std::memcmp(&got[p][i], &expected[p][i], sizeof(float)), 0)
                    << simd_target_name(target) << " plane " << p << " triangle " << i << ": " << got[p][i] << " vs "
                    << expected[p][i];
        }
    }
    use_simd_target(0);
}

}  // namespace
}  // namespace shade
