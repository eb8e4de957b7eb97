#include "core/materials.h"

#include <gtest/gtest.h>

namespace shade {
namespace {

TEST(Materials, DielectricMapping) {
    MetallicRoughness mr;
    mr.base_color = glm::vec4(0.8f, 0.4f, 0.2f, 0.5f);
    mr.metallic = 0.0f;
    mr.roughness = 0.5f;
    const Material m = material_from_metallic_roughness(mr);
    EXPECT_EQ(m.diffuse, glm::vec3(0.8f, 0.4f, 0.2f));
    EXPECT_EQ(m.ambient, m.diffuse);
    EXPECT_EQ(m.specular, glm::vec3(0.04f));
    const float alpha = 0.25f;  // roughness²
    EXPECT_FLOAT_EQ(m.shininess, 2.0f / (alpha * alpha) - 2.0f);
    EXPECT_FLOAT_EQ(m.alpha, 0.5f);
}

TEST(Materials, MetalHasNoDiffuseAndColouredSpecular) {
    MetallicRoughness mr;
    mr.base_color = glm::vec4(0.9f, 0.6f, 0.3f, 1.0f);
    mr.metallic = 1.0f;
    mr.roughness = 1.0f;
    const Material m = material_from_metallic_roughness(mr);
    EXPECT_EQ(m.diffuse, glm::vec3(0.0f));
    EXPECT_EQ(m.specular, glm::vec3(0.9f, 0.6f, 0.3f));
    EXPECT_FLOAT_EQ(m.shininess, 0.0f);
}

TEST(Materials, MirrorShininessIsClamped) {
    MetallicRoughness mr;
    mr.roughness = 0.0f;
    EXPECT_FLOAT_EQ(material_from_metallic_roughness(mr).shininess, max_mapped_shininess);
    mr.roughness = 0.05f;
    EXPECT_FLOAT_EQ(material_from_metallic_roughness(mr).shininess, max_mapped_shininess);
}

TEST(Materials, EmissiveStrengthScales) {
    MetallicRoughness mr;
    mr.emissive = glm::vec3(1.0f, 0.5f, 0.0f);
    mr.emissive_strength = 4.0f;
    EXPECT_EQ(material_from_metallic_roughness(mr).emission, glm::vec3(4.0f, 2.0f, 0.0f));
}

}  // namespace
}  // namespace shade
