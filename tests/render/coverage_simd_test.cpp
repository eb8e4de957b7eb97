// The SIMD coverage loop (core/render/coverage_simd.h) against the scalar one it replaces:
// the same owners and bit-identical depths, on every SIMD target this machine runs.
#include "core/render/coverage_simd.h"

#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "core/render/shading_simd.h"
#include "core/render/visibility.h"

namespace shade {
namespace {

/// Random triangles over a 256×256 image: tiny ones (slivers whose snapping flips
/// them included), tile-sized ones and ones far larger than a tile, at random depths,
/// with some sharing edges so the fill rule decides their pixels.
struct RandomFrame {
    static constexpr int size = 256;
    Frame frame;
    RenderPlan plan;
    Primitive primitive;
    std::vector<std::uint32_t> list;

    explicit RandomFrame(unsigned seed) {
        frame.plan = &plan;
        Draw d;
        d.primitive = &primitive;
        frame.draws.push_back(d);
        std::mt19937 rng(seed);
        std::uniform_real_distribution<double> unit(0.0, 1.0);
        auto vertex = [&](double x, double y, double z) {
            frame.screen.emplace_back();
            const glm::dvec4 clip(x / size * 2.0 - 1.0, 1.0 - y / size * 2.0, z, 1.0);
            EXPECT_TRUE(project_vertex(clip, size, size, frame.screen.back()));
            return std::uint32_t(frame.screen.size() - 1);
        };
        for (int n = 0; n < 3000; ++n) {
            const double scale = n % 3 == 0 ? 1.5 : n % 3 == 1 ? 40.0 : 300.0;
            const double cx = 40 + unit(rng) * 200, cy = 40 + unit(rng) * 200;
            std::array<std::uint32_t, 3> v;
            for (std::uint32_t& i : v)
                i = vertex(cx + (unit(rng) - 0.5) * scale, cy + (unit(rng) - 0.5) * scale, unit(rng) * 2.0 - 1.0);
            if (n % 7 == 0 && n > 0)
                v[0] = frame.triangles.back().vertices[0], v[1] = frame.triangles.back().vertices[1];  // a shared edge
            TriangleRecord r;
            if (setup_record({&frame.screen[v[0]], &frame.screen[v[1]], &frame.screen[v[2]]}, v, size, size,
                             CullMode::none, 0, 0, r)) {
                list.push_back(std::uint32_t(frame.triangles.size()));
                frame.triangles.push_back(r);
            }
        }
        frame.varyings.resize(frame.screen.size(), Varyings{glm::vec3(0.0f), glm::vec3(0.0f, 0.0f, 1.0f),
                                                            glm::vec2(0.0f), glm::vec4(1.0f), 1.0f});
    }

    /// The owners and depths of tile (tx, ty) with the given kernel choice.
    std::pair<std::vector<std::int32_t>, std::vector<double>> tile(int tx, int ty, KernelChoice kernel,
                                                                   std::uint64_t& covered, int samples = 1) {
        plan.kernel = kernel;
        const std::vector<glm::i64vec2> pattern = sample_pattern(samples);
        TileVisibility vis;
        vis.x0 = tx * tile_size, vis.y0 = ty * tile_size;
        vis.x1 = vis.x0 + tile_size - 1, vis.y1 = vis.y0 + tile_size - 1;
        vis.samples = samples;
        vis.sample_offsets = pattern.data();
        TileBuffers b;
        covered = tile_visibility(frame, {&list, std::uint32_t(frame.triangles.size())}, false, TransparencySort::none,
                                  vis, b);
        const std::size_t n = std::size_t(tile_size * tile_size * samples);
        return {std::vector<std::int32_t>(b.owner.begin(), b.owner.begin() + std::ptrdiff_t(n)),
                std::vector<double>(b.depth.begin(), b.depth.begin() + std::ptrdiff_t(n))};
    }
};

TEST(CoverageSimd, EveryTargetGivesTheScalarLoopsOwnersAndDepthsBitForBit) {
    RandomFrame f(7);
    ASSERT_GT(f.list.size(), 2000u);
    int sliver_records = 0;
    for (const TriangleRecord& r : f.frame.triangles) sliver_records += r.snapped_weights;
    for (std::int64_t target : simd_targets_available()) {
        use_simd_target(target);
        for (int ty = 0; ty < 4; ++ty) {
            for (int tx = 0; tx < 4; ++tx) {
                std::uint64_t covered_scalar = 0, covered_simd = 0;
                const auto [owner_scalar, depth_scalar] = f.tile(tx, ty, KernelChoice::scalar, covered_scalar);
                const auto [owner_simd, depth_simd] = f.tile(tx, ty, KernelChoice::automatic, covered_simd);
                EXPECT_EQ(covered_simd, covered_scalar) << simd_target_name(target) << " tile " << tx << "," << ty;
                EXPECT_EQ(owner_simd, owner_scalar) << simd_target_name(target) << " tile " << tx << "," << ty;
                EXPECT_EQ(0, std::memcmp(depth_simd.data(), depth_scalar.data(), depth_simd.size() * sizeof(double)))
                    << simd_target_name(target) << " tile " << tx << "," << ty;
            }
        }
    }
    use_simd_target(0);
    RecordProperty("sliver_records", sliver_records);
}

TEST(CoverageSimd, SeveralSamplesAPixelGiveTheScalarLoopsOwnersAndDepthsBitForBit) {
    // 4 samples a pixel share a vector on AVX2 and AVX-512 (a lane a sample); 9 does not
    // divide a vector, nor 4 one of SSE's two doubles, and those keep the scalar loop: the
    // comparison holds for every count and target all the same. Two tiles of the centre
    // (where most triangles overlap) keep it short.
    RandomFrame f(11);
    for (std::int64_t target : simd_targets_available()) {
        use_simd_target(target);
        for (int samples : {4, 9}) {
            for (int ty = 1; ty < 3; ++ty) {
                {
                    const int tx = ty;
                    std::uint64_t covered_scalar = 0, covered_simd = 0;
                    const auto [owner_scalar, depth_scalar] =
                        f.tile(tx, ty, KernelChoice::scalar, covered_scalar, samples);
                    const auto [owner_simd, depth_simd] =
                        f.tile(tx, ty, KernelChoice::automatic, covered_simd, samples);
                    const std::string what = simd_target_name(target) + " " + std::to_string(samples) + " spp, tile " +
                                             std::to_string(tx) + "," + std::to_string(ty);
                    EXPECT_EQ(covered_simd, covered_scalar) << what;
                    EXPECT_EQ(owner_simd, owner_scalar) << what;
                    EXPECT_EQ(0,
                              std::memcmp(depth_simd.data(), depth_scalar.data(), depth_simd.size() * sizeof(double)))
                        << what;
                }
            }
        }
    }
    use_simd_target(0);
}

}  // namespace
}  // namespace shade
