#include "core/scene/meshes.h"

#include <gtest/gtest.h>

namespace shade {
namespace {

/// Every triangle's winding (counter-clockwise from outside) agrees with its vertex normals.
void expect_outward(const Primitive& p) {
    for (std::size_t t = 0; t < p.indices.size(); t += 3) {
        const glm::vec3 a = p.positions[p.indices[t]], b = p.positions[p.indices[t + 1]],
                        c = p.positions[p.indices[t + 2]];
        const glm::vec3 face = glm::cross(b - a, c - a);
        for (int k = 0; k < 3; ++k)
            ASSERT_GT(glm::dot(face, p.normals[p.indices[t + std::size_t(k)]]), 0.0f) << "triangle " << t / 3;
    }
}

TEST(Meshes, SphereIsWoundOutwardWithUnitNormals) {
    const Primitive s = make_uv_sphere(16, 8, 2.0f);
    EXPECT_EQ(s.triangle_count(), 2u * 16 * (8 - 1));
    expect_outward(s);
    for (std::size_t i = 0; i < s.positions.size(); ++i) {
        EXPECT_NEAR(glm::length(s.normals[i]), 1.0f, 1e-6f);
        EXPECT_NEAR(glm::length(s.positions[i]), 2.0f, 1e-5f);
    }
}

TEST(Meshes, TorusIsWoundOutward) {
    const Primitive t = make_torus(16, 8, 0.75f, 0.35f);
    EXPECT_EQ(t.triangle_count(), 2u * 16 * 8);
    expect_outward(t);
}

}  // namespace
}  // namespace shade
