#include "core/lighting/materials.h"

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
    const float alpha = 0.25f;  // roughness²
    EXPECT_EQ(m.specular, glm::vec3(0.04f * (1.0f - alpha)));
    EXPECT_FLOAT_EQ(m.shininess, 2.0f / (alpha * alpha) - 2.0f);
    EXPECT_FLOAT_EQ(m.alpha, 0.5f);
}

TEST(Materials, SmoothMetalHasNoDiffuseAndColouredSpecular) {
    MetallicRoughness mr;
    mr.base_color = glm::vec4(0.9f, 0.6f, 0.3f, 1.0f);
    mr.metallic = 1.0f;
    mr.roughness = 0.0f;
    const Material m = material_from_metallic_roughness(mr);
    EXPECT_EQ(m.diffuse, glm::vec3(0.0f));
    EXPECT_EQ(m.specular, glm::vec3(0.9f, 0.6f, 0.3f));
    EXPECT_EQ(m.ambient, m.specular);  // a metal returns light from everywhere by its lobe
    EXPECT_FLOAT_EQ(m.shininess, max_mapped_shininess);
}

TEST(Materials, RoughMetalIsItsColourNotAConstantHighlight) {
    // Roughness 1 would be exponent 0, a highlight equal everywhere on the lit side:
    // the whole reflectance goes to the diffuse term instead.
    MetallicRoughness mr;
    mr.base_color = glm::vec4(0.9f, 0.6f, 0.3f, 1.0f);
    mr.metallic = 1.0f;
    mr.roughness = 1.0f;
    const Material m = material_from_metallic_roughness(mr);
    EXPECT_EQ(m.diffuse, glm::vec3(0.9f, 0.6f, 0.3f));
    EXPECT_EQ(m.specular, glm::vec3(0.0f));
    EXPECT_EQ(m.ambient, m.diffuse);
    // Half-rough (α = 0.25): a quarter diffuse, three quarters specular, exponent 30.
    mr.roughness = 0.5f;
    const Material half = material_from_metallic_roughness(mr);
    EXPECT_NEAR(half.diffuse.r, 0.25f * 0.9f, 1e-6f);
    EXPECT_NEAR(half.specular.r, 0.75f * 0.9f, 1e-6f);
    EXPECT_FLOAT_EQ(half.shininess, 30.0f);
    EXPECT_NEAR(half.ambient.r, 0.9f, 1e-6f);
}

TEST(Materials, MapsVaryTheInputsPerPoint) {
    GltfMaterialInputs in;
    in.base_color = glm::vec4(0.5f, 1.0f, 1.0f, 1.0f);
    in.metallic = 1.0f;
    in.roughness = 1.0f;
    in.emissive = glm::vec3(2.0f, 1.0f, 0.0f);
    in.occlusion_strength = 0.5f;
    MapTexels t;
    t[MapSlot::base_color] = glm::vec4(0.5f, 0.25f, 1.0f, 0.5f);
    t[MapSlot::metallic_roughness] = glm::vec4(1.0f, 0.0f, 0.0f, 1.0f);  // G = 0: mirror, B = 0: dielectric
    t[MapSlot::occlusion] = glm::vec4(0.2f, 1.0f, 1.0f, 1.0f);
    t[MapSlot::emissive] = glm::vec4(0.5f, 0.5f, 0.5f, 1.0f);
    const ClassicMaterial m = classic_from_gltf(in, t);
    EXPECT_EQ(m.diffuse, glm::vec3(0.25f, 0.25f, 1.0f));
    EXPECT_EQ(m.specular, glm::vec3(0.04f));
    EXPECT_FLOAT_EQ(m.shininess, max_mapped_shininess);
    // Occlusion 0.2 at strength 0.5: ambient × (1 + 0.5·(0.2 − 1)) = × 0.6.
    EXPECT_NEAR(m.ambient.b, 0.6f, 1e-6f);
    EXPECT_EQ(m.emission, glm::vec3(1.0f, 0.5f, 0.0f));
    EXPECT_FLOAT_EQ(m.alpha, 0.5f);
}

TEST(Materials, SpecularGlossinessIsTheLecturesOwnMaterial) {
    GltfMaterialInputs in;
    in.workflow = Workflow::specular_glossiness;
    in.base_color = glm::vec4(0.8f, 0.8f, 0.8f, 1.0f);  // diffuseFactor
    in.specular_color = glm::vec3(0.5f, 0.25f, 0.0f);   // specularFactor
    in.roughness = 0.0f;                                // glossiness 1
    const ClassicMaterial m = classic_from_gltf(in, MapTexels{});
    EXPECT_EQ(m.specular, glm::vec3(0.5f, 0.25f, 0.0f));
    EXPECT_EQ(m.diffuse, glm::vec3(0.4f));  // × (1 − max(specular))
    EXPECT_FLOAT_EQ(m.shininess, max_mapped_shininess);
    MapTexels t;
    t[MapSlot::specular_glossiness] = glm::vec4(1.0f, 1.0f, 1.0f, 0.5f);  // glossiness 0.5: roughness 0.5
    EXPECT_FLOAT_EQ(classic_from_gltf(in, t).shininess, 30.0f);
}

TEST(Materials, KhrMaterialsSpecularTintsTheDielectricReflectance) {
    GltfMaterialInputs in;
    in.metallic = 0.0f;
    in.roughness = 0.0f;
    in.specular_color = glm::vec3(2.0f, 1.0f, 0.5f);
    in.specular_weight = 0.5f;
    const ClassicMaterial m = classic_from_gltf(in, MapTexels{});
    EXPECT_NEAR(m.specular.r, 0.04f, 1e-7f);
    EXPECT_NEAR(m.specular.g, 0.02f, 1e-7f);
    EXPECT_NEAR(m.specular.b, 0.01f, 1e-7f);
}

TEST(Materials, TextureTransformRotatesAsTheSampleModelSays) {
    // Offset after rotation after scale; a quarter turn takes u to −v.
    const glm::mat3 m = texture_transform(glm::vec2(0.5f, 0.0f), 1.57079633f, glm::vec2(2.0f, 1.0f));
    const glm::vec3 uv = m * glm::vec3(1.0f, 0.0f, 1.0f);
    EXPECT_NEAR(uv.x, 0.5f, 1e-6f);
    EXPECT_NEAR(uv.y, -2.0f, 1e-6f);
}

TEST(Materials, ConfigFixedParametersWinOverTheMaps) {
    Material m = material_from_metallic_roughness(MetallicRoughness{});
    m.diffuse = glm::vec3(0.1f, 0.2f, 0.3f);
    m.fixed.diffuse = true;
    m.gltf->map(MapSlot::metallic_roughness).texture = 0;
    MapTexels t;
    t[MapSlot::base_color] = glm::vec4(0.5f);
    EXPECT_EQ(m.at(t).diffuse, glm::vec3(0.05f, 0.1f, 0.15f));  // colour material: × the base texel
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
