// The rasteriser's exactness: fill rule, clipping, interpolation weights.
#include "core/render/raster.h"

#include <random>

#include <tuple>

#include <gtest/gtest.h>

namespace shade {
namespace {

ClipVertex at_pixel(double x, double y, int width, int height, std::uint32_t id) {
    // Clip coordinates (w = 1) that land on pixel position (x, y), y down.
    return {glm::vec4(float(x / width * 2.0 - 1.0), float(1.0 - y / height * 2.0), 0.0f, 1.0f), id};
}

std::vector<int> coverage_count(const std::vector<ScreenTriangle>& tris, int width, int height) {
    std::vector<int> count(std::size_t(width * height), 0);
    for (const ScreenTriangle& t : tris) {
        cover_tile(t, 0, 0, width - 1, height - 1, [&](int x, int y) { ++count[std::size_t(y * width + x)]; });
    }
    return count;
}

TEST(Raster, SharedEdgeCoversEveryPixelExactlyOnce) {
    const int w = 32, h = 32;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> offset(0.0, 1.0);
    for (int trial = 0; trial < 200; ++trial) {
        // A quad with corners on arbitrary sub-pixel positions, split along a diagonal;
        // every eighth trial puts corners exactly on pixel centres (the tie case).
        const bool centres = trial % 8 == 0;
        auto jitter = [&] { return centres ? 0.5 : offset(rng); };
        const double x0 = 3 + jitter(), y0 = 2 + jitter(), x1 = 27 + jitter(), y1 = 29 + jitter();
        const ClipVertex a = at_pixel(x0, y0, w, h, 0), b = at_pixel(x1, y0 + jitter(), w, h, 1);
        const ClipVertex c = at_pixel(x1 + jitter(), y1, w, h, 2), d = at_pixel(x0 - jitter(), y1, w, h, 3);
        std::vector<ScreenTriangle> tris(2);
        ASSERT_TRUE(setup_triangle(a, d, c, w, h, CullMode::none, 0, 0, tris[0]));
        ASSERT_TRUE(setup_triangle(a, c, b, w, h, CullMode::none, 0, 1, tris[1]));
        const std::vector<int> both = coverage_count(tris, w, h);
        // The snapped quad a-b-c-d (positive orientation on screen, y down): a pixel
        // centre strictly inside it must be drawn exactly once, one strictly outside never.
        std::int64_t qx[4], qy[4];
        for (const ScreenTriangle& t : tris) {
            for (int k = 0; k < 3; ++k) {
                qx[t.attributes[std::size_t(k)]] = t.x[std::size_t(k)];
                qy[t.attributes[std::size_t(k)]] = t.y[std::size_t(k)];
            }
        }
        int interior = 0;
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) {
                const std::int64_t px = x * subpixel_one + subpixel_one / 2, py = y * subpixel_one + subpixel_one / 2;
                bool inside = true, outside = false;
                for (int e = 0; e < 4; ++e) {
                    const int a0 = e, b0 = (e + 1) % 4;
                    const std::int64_t v = (qx[b0] - qx[a0]) * (py - qy[a0]) - (qy[b0] - qy[a0]) * (px - qx[a0]);
                    inside &= v > 0;
                    outside |= v < 0;
                }
                const int n = both[std::size_t(y * w + x)];
                interior += inside;
                if (inside) {
                    ASSERT_EQ(n, 1) << "pixel " << x << "," << y << " trial " << trial;
                }
                if (outside) {
                    ASSERT_EQ(n, 0) << "pixel " << x << "," << y << " trial " << trial;
                }
                ASSERT_LE(n, 1);
            }
        }
        ASSERT_GT(interior, 500);
    }
}

TEST(Raster, FanAroundAVertexCoversEachPixelOnce) {
    // Eight triangles around one interior point: every pixel of the octagon is drawn once.
    const int w = 40, h = 40;
    const double cx = 20.3, cy = 19.7;
    std::vector<ScreenTriangle> tris;
    for (int k = 0; k < 8; ++k) {
        const double a0 = k * std::numbers::pi / 4, a1 = (k + 1) * std::numbers::pi / 4;
        ScreenTriangle t;
        if (setup_triangle(at_pixel(cx, cy, w, h, 0), at_pixel(cx + 15 * std::cos(a0), cy + 15 * std::sin(a0), w, h, 1),
                           at_pixel(cx + 15 * std::cos(a1), cy + 15 * std::sin(a1), w, h, 2), w, h, CullMode::none, 0,
                           0, t)) {
            tris.push_back(t);
        }
    }
    ASSERT_EQ(tris.size(), 8u);
    const std::vector<int> count = coverage_count(tris, w, h);
    for (int v : count) ASSERT_LE(v, 1);
    EXPECT_EQ(count[std::size_t(20 * w + 20)], 1);
}

TEST(Raster, BackFacesAreCulledOnRequest) {
    const int w = 16, h = 16;
    ScreenTriangle t;
    // Counter-clockwise in NDC (y up): a front face.
    const ClipVertex a = at_pixel(2, 14, w, h, 0), b = at_pixel(14, 14, w, h, 1), c = at_pixel(8, 2, w, h, 2);
    EXPECT_TRUE(setup_triangle(a, b, c, w, h, CullMode::back, 0, 0, t));
    EXPECT_TRUE(t.front_facing);
    EXPECT_FALSE(setup_triangle(a, c, b, w, h, CullMode::back, 0, 0, t));
    EXPECT_TRUE(setup_triangle(a, c, b, w, h, CullMode::none, 0, 0, t));
    EXPECT_FALSE(t.front_facing);
}

TEST(Raster, WeightsReproduceVertices) {
    const int w = 16, h = 16;
    ScreenTriangle t;
    ASSERT_TRUE(setup_triangle(at_pixel(2.5, 14.5, w, h, 0), at_pixel(14.5, 14.5, w, h, 1), at_pixel(8.5, 2.5, w, h, 2),
                               w, h, CullMode::none, 0, 0, t));
    // At a vertex the weight of that vertex is one.
    for (int i = 0; i < 3; ++i) {
        const glm::dvec3 s =
            screen_weights(t, double(t.x[std::size_t(i)]) / subpixel_one, double(t.y[std::size_t(i)]) / subpixel_one);
        EXPECT_NEAR(s[i], 1.0, 1e-12);
        EXPECT_NEAR(s.x + s.y + s.z, 1.0, 1e-12);
    }
}

TEST(Raster, PerspectiveWeightsFollowOneOverW) {
    ScreenTriangle t;
    ClipVertex a{glm::vec4(-1, -1, 0, 1), 0}, b{glm::vec4(4, -4, 0, 4), 1}, c{glm::vec4(-1, 1, 0, 1), 2};
    ASSERT_TRUE(setup_triangle(a, b, c, 64, 64, CullMode::none, 0, 0, t));
    // The screen midpoint of edge a–b (w 1 and 4): screen weights 1/2 and 1/2 become
    // perspective weights ∝ (1/2)/w, i.e. (0.5, 0.125)/0.625.
    auto slot = [&](std::uint32_t id) { return t.attributes[0] == id ? 0 : (t.attributes[1] == id ? 1 : 2); };
    const int ia = slot(0), ib = slot(1);
    const double mx = double(t.x[std::size_t(ia)] + t.x[std::size_t(ib)]) / 2 / subpixel_one;
    const double my = double(t.y[std::size_t(ia)] + t.y[std::size_t(ib)]) / 2 / subpixel_one;
    const glm::vec3 p = perspective_weights(t, screen_weights(t, mx, my));
    EXPECT_NEAR(p[ia], 0.8f, 1e-6f);
    EXPECT_NEAR(p[ib], 0.2f, 1e-6f);
}

TEST(Raster, ClippingAgainstNearPlaneKeepsTheVisiblePart) {
    const ClipPlanes planes = make_clip_planes(64, 64);
    // One vertex behind the eye (w < 0).
    const std::array<ClipVertex, 3> tri{ClipVertex{glm::vec4(0, 0, 0.5f, 1), 0},
                                        ClipVertex{glm::vec4(0.5f, 0, 0.5f, 1), 1},
                                        ClipVertex{glm::vec4(0, 0.5f, -3, -2), 2}};
    std::uint32_t next = 3;
    const auto poly = clip_triangle(tri, planes, [&](const ClipVertex& p, const ClipVertex& q, float s) {
        return ClipVertex{glm::mix(p.clip, q.clip, s), next++};
    });
    ASSERT_EQ(poly.size(), 4u);
    for (const ClipVertex& v : poly) EXPECT_GE(v.clip.z + v.clip.w, -1e-6f);
}

/// What binning reads of a triangle: its bounds.
std::vector<TriangleRecord> bounds_of(const std::vector<ScreenTriangle>& tris) {
    std::vector<TriangleRecord> out(tris.size());
    for (std::size_t i = 0; i < tris.size(); ++i) {
        out[i].min_x = tris[i].min_x, out[i].min_y = tris[i].min_y, out[i].max_x = tris[i].max_x,
        out[i].max_y = tris[i].max_y;
    }
    return out;
}

TEST(Raster, BinningKeepsSubmissionOrder) {
    std::vector<ScreenTriangle> tris(3);
    for (std::uint32_t i = 0; i < 3; ++i) {
        ASSERT_TRUE(setup_triangle(at_pixel(1, 1, 200, 100, 0), at_pixel(190, 1, 200, 100, 1),
                                   at_pixel(1, 90, 200, 100, 2), 200, 100, CullMode::none, i, i, tris[i]));
    }
    const TileBins bins = bin_triangles(bounds_of(tris), 200, 100);
    EXPECT_EQ(bins.tiles_x, 4);
    EXPECT_EQ(bins.tiles_y, 2);
    EXPECT_EQ(bins.triangles[0], (std::vector<std::uint32_t>{0, 1, 2}));
}

TEST(Raster, ParallelBinningGivesTheSameListsAsSerial) {
    // Enough triangles to be binned in runs; spread over the image, some spanning tiles.
    std::vector<ScreenTriangle> tris(70000);
    for (std::uint32_t i = 0; i < tris.size(); ++i) {
        const int x = int(i * 37 % 180), y = int(i * 53 % 80), size = 1 + int(i % 90);
        ASSERT_TRUE(setup_triangle(at_pixel(x, y, 200, 100, 0), at_pixel(std::min(199, x + size), y, 200, 100, 1),
                                   at_pixel(x, std::min(99, y + size / 2 + 1), 200, 100, 2), 200, 100, CullMode::none,
                                   i, i, tris[i]));
    }
    const std::vector<TriangleRecord> records = bounds_of(tris);
    const TileBins one = bin_triangles(records, 200, 100, 1), two = bin_triangles(records, 200, 100, 2),
                   seven = bin_triangles(records, 200, 100, 7);
    EXPECT_EQ(one.triangles, two.triangles);
    EXPECT_EQ(one.triangles, seven.triangles);
    for (const auto& list : one.triangles) EXPECT_TRUE(std::is_sorted(list.begin(), list.end()));
}

}  // namespace
}  // namespace shade

namespace shade {
namespace {

TEST(Raster, AtOneSampleATriangleBetweenPixelCentresIsDroppedAtSetUp) {
    // Inside pixel (10, 10), away from its centre (10.5, 10.5).
    std::array<ScreenVertex, 3> v;
    for (const auto& [i, x, y] :
         {std::tuple{0, 10.05, 10.05}, std::tuple{1, 10.05, 10.3}, std::tuple{2, 10.3, 10.05}}) {
        ASSERT_TRUE(project_vertex(glm::dvec4(x / 32.0 * 2.0 - 1.0, 1.0 - y / 32.0 * 2.0, 0.0, 1.0), 32, 32,
                                   v[std::size_t(i)]));
    }
    TriangleRecord r{};
    EXPECT_TRUE(setup_record({&v[0], &v[1], &v[2]}, {0, 1, 2}, 32, 32, CullMode::none, 0, 0, r));  // any pattern: kept
    EXPECT_EQ(r.min_x, 10);
    EXPECT_EQ(r.max_x, 10);
    const SampleExtent centre{subpixel_one / 2, subpixel_one / 2, subpixel_one / 2, subpixel_one / 2};
    EXPECT_FALSE(setup_record({&v[0], &v[1], &v[2]}, {0, 1, 2}, 32, 32, CullMode::none, 0, 0, r, centre));
    // A triangle over the centre keeps exactly that pixel.
    ASSERT_TRUE(project_vertex(glm::dvec4(10.8 / 32.0 * 2.0 - 1.0, 1.0 - 10.8 / 32.0 * 2.0, 0.0, 1.0), 32, 32, v[0]));
    ASSERT_TRUE(setup_record({&v[0], &v[1], &v[2]}, {0, 1, 2}, 32, 32, CullMode::none, 0, 0, r, centre));
    EXPECT_EQ(r.min_x, 10);
    EXPECT_EQ(r.max_x, 10);
    EXPECT_EQ(r.min_y, 10);
    EXPECT_EQ(r.max_y, 10);
}

}  // namespace
}  // namespace shade

namespace shade {
namespace {

TEST(Raster, TheStandardPlanesOutcodeIsTheGenericOne) {
    const ClipPlanes fast = make_clip_planes(1920, 1080);
    ClipPlanes generic = fast;
    generic.standard = false;
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    const double gx = fast.guard_x, gy = fast.guard_y;
    const glm::dvec4 edges[] = {{0, 0, -1, 1},  {0, 0, 1, 1}, {gx, 0, 0, 1}, {-gx, 0, 0, 1},       {0, gy, 0, 1},
                                {0, -gy, 0, 1}, {0, 0, 0, 0}, {0, 0, 0, -1}, {-0.0, -0.0, -0.0, 1}};
    for (const glm::dvec4& c : edges)
        EXPECT_EQ(outcode(c, fast), outcode(c, generic)) << c.x << " " << c.y << " " << c.z << " " << c.w;
    for (int i = 0; i < 100000; ++i) {
        const double w = u(rng);
        const glm::dvec4 c(u(rng) * gx * 1.5, u(rng) * gy * 1.5, u(rng), w);
        ASSERT_EQ(outcode(c, fast), outcode(c, generic)) << c.x << " " << c.y << " " << c.z << " " << c.w;
    }
}

}  // namespace
}  // namespace shade
