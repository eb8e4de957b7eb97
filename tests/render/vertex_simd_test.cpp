// The vertex stage's projection in SIMD lanes (core/render/vertex_simd.h) against its
// scalar reference: the same outcodes and bit-identical screen positions, on every SIMD
// target this machine runs, for vertices inside, outside and behind the camera, on the
// guard band, non-finite, and at the ends of the pixel range.
#include "core/render/vertex_simd.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "core/render/shading_simd.h"

namespace shade {
namespace {

TEST(VertexSimd, ProjectionIsTheScalarOneBitForBitOnEveryTarget) {
    std::mt19937 rng(17);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    std::vector<glm::vec3> positions;
    for (int i = 0; i < 4000; ++i) {
        const float scale = i % 4 == 0 ? 1.0f : i % 4 == 1 ? 10.0f : i % 4 == 2 ? 1e4f : 1e-3f;
        positions.emplace_back(unit(rng) * scale, unit(rng) * scale, unit(rng) * scale);
    }
    const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
    for (const glm::vec3& odd : {glm::vec3(nan, 0, 0), glm::vec3(0, inf, 0), glm::vec3(0, 0, -inf),
                                 glm::vec3(0, 0, 2.6f), glm::vec3(3e38f, 0, 0), glm::vec3(0, 0, 2.5f)})
        positions.insert(positions.begin() + std::ptrdiff_t(rng() % positions.size()), odd);
    ProjectionInputs in;
    in.positions = positions.data();
    in.world_from_object =
        glm::rotate(glm::scale(glm::mat4(1.0f), glm::vec3(1.3f, 0.7f, 1.1f)), 0.4f, glm::vec3(0.2f, 1.0f, 0.1f));
    in.world_from_object[3] = glm::vec4(0.1f, -0.2f, 0.3f, 1.0f);
    in.width = 1920, in.height = 1080;
    in.clip_from_world = glm::dmat4(glm::perspective(0.9, 1920.0 / 1080.0, 0.05, 100.0)) *
                         glm::lookAt(glm::dvec3(0.0, 0.3, 2.6), glm::dvec3(0.0), glm::dvec3(0.0, 1.0, 0.0));
    in.planes = make_clip_planes(in.width, in.height);
    ASSERT_TRUE(in.planes.standard);
    const std::size_t n = positions.size();
    std::vector<ScreenVertex> expected(n), got(n);
    std::vector<std::uint8_t> expected_codes(n), got_codes(n);
    project_vertices_scalar(in, 0, n, expected.data(), expected_codes.data());
    std::size_t inside = 0, outside = 0;
    for (std::uint8_t c : expected_codes) (c == 0 ? inside : outside) += 1;
    ASSERT_GT(inside, n / 10);
    ASSERT_GT(outside, n / 10);
    for (std::int64_t target : simd_targets_available()) {
        use_simd_target(target);
        for (std::size_t begin : {std::size_t(0), std::size_t(3)}) {  // runs not a multiple of any lane count
            std::fill(got_codes.begin(), got_codes.end(), std::uint8_t(0xff));
            project_vertices(in, begin, n - 1, got.data(), got_codes.data());
            for (std::size_t i = begin; i < n - 1; ++i) {
                ASSERT_EQ(got_codes[i], expected_codes[i]) << simd_target_name(target) << " vertex " << i;
                if (expected_codes[i] != 0) continue;
                const ScreenVertex &a = got[i], &b = expected[i];
                EXPECT_TRUE(std::memcmp(&a.fx, &b.fx, sizeof(double)) == 0 && std::memcmp(&a.fy, &b.fy, 8) == 0 &&
                            std::memcmp(&a.z, &b.z, 8) == 0 && std::memcmp(&a.inv_w, &b.inv_w, 8) == 0 && a.x == b.x &&
                            a.y == b.y)
                    << simd_target_name(target) << " vertex " << i;
            }
            EXPECT_EQ(got_codes[n - 1], 0xff) << "past the run: untouched";
        }
    }
    use_simd_target(0);
}

TEST(VertexSimd, WorldPositionsAndNormalsAreTheScalarOnesBitForBitOnEveryTarget) {
    std::mt19937 rng(29);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    std::vector<glm::vec3> positions, normals;
    for (int i = 0; i < 3000; ++i) {
        const float scale = i % 3 == 0 ? 1.0f : i % 3 == 1 ? 1e4f : 1e-4f;
        positions.emplace_back(unit(rng) * scale, unit(rng) * scale, unit(rng) * scale);
        normals.emplace_back(unit(rng) * scale, unit(rng) * scale, unit(rng) * scale);
    }
    const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
    normals[5] = glm::vec3(0.0f), normals[17] = glm::vec3(nan, 0, 0), normals[40] = glm::vec3(inf, 1, 0);
    normals[41] = glm::vec3(3e38f, 3e38f, 0);  // a length that overflows
    SurfaceInputs in;
    in.positions = positions.data(), in.normals = normals.data();
    in.world_from_object =
        glm::rotate(glm::scale(glm::mat4(1.0f), glm::vec3(1.3f, -0.7f, 1.1f)), 0.4f, glm::vec3(0.2f, 1.0f, 0.1f));
    in.world_from_object[3] = glm::vec4(0.1f, -0.2f, 0.3f, 1.0f);
    in.normal_matrix = glm::transpose(glm::inverse(glm::mat3(in.world_from_object)));
    std::vector<std::uint32_t> used;
    for (std::uint32_t i = 0; i < positions.size(); ++i)
        if (rng() % 3 != 0) used.push_back(i);
    const std::size_t n = used.size() - 1;  // not a multiple of any lane count
    std::vector<glm::vec3> world(n), normal(n), expected_world(n), expected_normal(n);
    world_normals_scalar(in, used.data(), n, expected_world.data(), expected_normal.data());
    for (std::int64_t target : simd_targets_available()) {
        use_simd_target(target);
        world_normals(in, used.data(), n, world.data(), normal.data());
        for (std::size_t k = 0; k < n; ++k) {
            ASSERT_EQ(std::memcmp(&world[k], &expected_world[k], sizeof(glm::vec3)), 0)
                << simd_target_name(target) << " vertex " << used[k];
            ASSERT_EQ(std::memcmp(&normal[k], &expected_normal[k], sizeof(glm::vec3)), 0)
                << simd_target_name(target) << " vertex " << used[k];
        }
    }
    use_simd_target(0);
}

}  // namespace
}  // namespace shade
