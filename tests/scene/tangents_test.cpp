// Tangent generation (core/scene/tangents.cpp) against the MikkTSpace tangents that
// NormalTangentMirrorTest carries, whose mirrored uvs catch a wrong bitangent sign.
#include <gtest/gtest.h>

#include "core/scene/scene.h"
#include "tests/test_util.h"

namespace shade {
namespace {

TEST(Tangents, GeneratedAgreeWithTheFilesMikkTSpaceTangents) {
    const Scene scene = load_gltf(test::models_dir() / "NormalTangentMirrorTest/glTF/NormalTangentMirrorTest.gltf");
    ASSERT_EQ(scene.primitives.size(), 1u);
    const Primitive& file = scene.primitives[0];
    ASSERT_FALSE(file.tangents.empty());
    ASSERT_FALSE(file.tangents_generated);
    Primitive generated = file;
    generated.tangents.clear();
    generate_tangents(generated, 0);
    ASSERT_TRUE(generated.tangents_generated);
    // Vertices keep their numbers (split copies are added at the end); a split copy
    // stands for the same corner with the other handedness.
    std::size_t same_sign = 0, aligned = 0, corners = 0;
    for (std::size_t k = 0; k < file.indices.size(); ++k) {
        const glm::vec4 expected = file.tangents[file.indices[k]];
        const glm::vec4 got = generated.tangents[generated.indices[k]];
        ++corners;
        same_sign += expected.w == got.w;
        aligned += glm::dot(glm::vec3(expected), glm::vec3(got)) > 0.99f;
    }
    EXPECT_EQ(same_sign, corners) << "bitangent signs differ";
    EXPECT_GE(double(aligned) / double(corners), 0.99) << aligned << " of " << corners << " corners";
}

TEST(Tangents, MirroredUvsFlipTheBitangent) {
    // Two triangles of one quad, the second with its u mirrored: each gets the sign
    // its own uv orientation gives, and the shared edge's vertices are split.
    Primitive p;
    p.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    p.normals.assign(4, glm::vec3(0, 0, 1));
    p.texcoords = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
    p.indices = {0, 1, 2, 0, 2, 3};
    generate_tangents(p, 0);
    for (std::uint32_t i : p.indices) {
        EXPECT_NEAR(p.tangents[i].x, 1.0f, 1e-6f);
        // The bitangent points up the image (toward decreasing v, OpenGL's normal-map
        // convention): +y here, so with n = +z and t = +x, b = w·(n × t) gives w = +1.
        EXPECT_EQ(p.tangents[i].w, 1.0f);
    }
    Primitive mirrored = p;
    mirrored.tangents.clear();
    mirrored.texcoords = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
    mirrored.texcoords[3] = {2, 0};  // the second triangle's uv turns over
    generate_tangents(mirrored, 0);
    EXPECT_GT(mirrored.positions.size(), 4u);  // split at the shared edge
    EXPECT_EQ(mirrored.tangents[mirrored.indices[0]].w, 1.0f);
    EXPECT_EQ(mirrored.tangents[mirrored.indices[5]].w, -1.0f);
}

}  // namespace
}  // namespace shade
