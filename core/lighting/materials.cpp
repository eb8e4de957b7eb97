#include "core/lighting/materials.h"

#include <algorithm>
#include <cmath>

namespace shade {

const char* to_string(MapSlot slot) {
    // In the enum's order: the names the glTF file's maps go by in messages and stats.
    static constexpr const char* names[map_slot_count] = {"base_color", "metallic_roughness", "normal",
                                                          "occlusion",  "emissive",           "specular_glossiness",
                                                          "specular",   "specular_color"};
    static_assert(int(MapSlot::specular_color) + 1 == map_slot_count);
    return names[std::size_t(slot)];
}

bool slot_is_srgb(MapSlot slot) {
    return slot == MapSlot::base_color || slot == MapSlot::emissive || slot == MapSlot::specular_glossiness ||
           slot == MapSlot::specular_color;
}

glm::mat3 texture_transform(glm::vec2 offset, float rotation, glm::vec2 scale) {
    const float c = std::cos(rotation), s = std::sin(rotation);
    // Column-major: u' = c·u + s·v, v' = −s·u + c·v. The extension's GLSL listing
    // reads as the transpose; its sample model (TextureTransformTest: the arrow must
    // meet the green marker, not the red one) decides; tests/scene/gltf_samples_test.cpp and
    // tests/lighting/materials_test.cpp pin it.
    const glm::mat3 translation(1, 0, 0, 0, 1, 0, offset.x, offset.y, 1);
    const glm::mat3 rotate(c, -s, 0, s, c, 0, 0, 0, 1);
    const glm::mat3 scaling(scale.x, 0, 0, 0, scale.y, 0, 0, 0, 1);
    return translation * rotate * scaling;
}

float shininess_from_roughness(float roughness) {
    const float r = std::clamp(roughness, 0.0f, 1.0f);
    const float alpha = r * r;
    // α → 0 would give an infinite exponent; the clamp keeps a mirror finite.
    const float shininess = alpha > 0.0f ? 2.0f / (alpha * alpha) - 2.0f : max_mapped_shininess;
    return std::clamp(shininess, 0.0f, max_mapped_shininess);
}

ClassicMaterial classic_from_gltf(const GltfMaterialInputs& in, const MapTexels& t) {
    ClassicMaterial m;
    const glm::vec4 base = in.base_color * t[MapSlot::base_color];
    const glm::vec3 rgb(base);
    m.alpha = base.a;
    m.emission = in.emissive * glm::vec3(t[MapSlot::emissive]);
    switch (in.workflow) {
        case Workflow::unlit:
            // The base colour shown as it is: in this model, emission.
            m.emission = rgb;
            m.ambient = m.diffuse = m.specular = glm::vec3(0.0f);
            m.shininess = 0.0f;
            return m;
        case Workflow::specular_glossiness: {
            const glm::vec4 sg = t[MapSlot::specular_glossiness];
            const glm::vec3 reflectance = glm::clamp(in.specular_color * glm::vec3(sg), 0.0f, 1.0f);
            const float roughness = 1.0f - std::clamp((1.0f - in.roughness) * sg.a, 0.0f, 1.0f);
            const float alpha = roughness * roughness;
            m.shininess = shininess_from_roughness(roughness);
            m.specular = reflectance * (1.0f - alpha);
            m.diffuse = rgb * (1.0f - std::max({reflectance.r, reflectance.g, reflectance.b})) + alpha * reflectance;
            m.ambient = m.diffuse + m.specular;
            break;
        }
        case Workflow::metallic_roughness:
        default: {
            const glm::vec4 mr = t[MapSlot::metallic_roughness];
            const float metallic = std::clamp(in.metallic * mr.b, 0.0f, 1.0f);
            const float roughness = std::clamp(in.roughness * mr.g, 0.0f, 1.0f);
            const glm::vec3 f0 = glm::min(glm::vec3(0.04f) * in.specular_color * glm::vec3(t[MapSlot::specular_color]),
                                          glm::vec3(1.0f)) *
                                 (in.specular_weight * t[MapSlot::specular].a);
            const float alpha = roughness * roughness;
            m.specular = glm::mix(f0, rgb, metallic) * (1.0f - alpha);
            m.diffuse = rgb * (1.0f - metallic * (1.0f - alpha));
            m.shininess = shininess_from_roughness(roughness);
            m.ambient = m.diffuse + metallic * m.specular;
            break;
        }
    }
    const float occlusion = 1.0f + in.occlusion_strength * (t[MapSlot::occlusion].r - 1.0f);
    m.ambient *= occlusion;
    return m;
}

Material material_from_metallic_roughness(const MetallicRoughness& mr) {
    GltfMaterialInputs in;
    in.base_color = mr.base_color;
    in.metallic = mr.metallic;
    in.roughness = mr.roughness;
    in.emissive = mr.emissive * mr.emissive_strength;
    return material_from_gltf(in);
}

Material material_from_gltf(const GltfMaterialInputs& in) {
    Material m;
    static_cast<ClassicMaterial&>(m) = classic_from_gltf(in, MapTexels{});
    m.gltf = in;
    return m;
}

bool Material::needs_maps() const {
    if (!gltf) return false;
    for (int s = 0; s < map_slot_count; ++s) {
        const TextureSlot& slot = gltf->maps[std::size_t(s)];
        if (!slot.used()) continue;
        if (MapSlot(s) != MapSlot::base_color) return true;
        if (slot.transformed) return true;
    }
    if (!gltf->map(MapSlot::base_color).used()) return false;
    // The base texture alone: GL's colour material (texel ⊗ ambient and diffuse) is
    // the mapping exactly when the texel enters nothing else.
    switch (gltf->workflow) {
        case Workflow::unlit:
            return !fixed.emission;
        case Workflow::specular_glossiness:
            return true;  // the texel enters diffuse's α·s share and ambient's specular too
        case Workflow::metallic_roughness:
        default:
            return gltf->metallic > 0.0f && !fixed.specular;
    }
}

bool Material::specular_with_maps() const {
    const auto positive = [](const glm::vec3& s) { return glm::any(glm::greaterThan(s, glm::vec3(0.0f))); };
    if (positive(specular)) return true;
    if (!needs_maps() || fixed.specular) return false;
    // The mapping's specular is mix(f0, base, metallic)·(1 − α) (spec-gloss: s·(1 − α)).
    // Every texel but the metallic-roughness one only scales a factor, so it is non-zero
    // somewhere only if it is at white; the metallic-roughness texel can take roughness to
    // 0 (G = 0: 1 − α = 1) and metallic anywhere from 0 to its factor (B), and the mix is
    // linear in metallic, so its ends bound it.
    for (const float metallic_texel : {0.0f, 1.0f}) {
        MapTexels texels;
        texels[MapSlot::metallic_roughness] = glm::vec4(1.0f, 0.0f, metallic_texel, 1.0f);
        if (positive(at(texels).specular)) return true;
    }
    return false;
}

ClassicMaterial Material::at(const MapTexels& texels) const {
    ClassicMaterial m = gltf ? classic_from_gltf(*gltf, texels)
                             : ClassicMaterial{ambient, diffuse, specular, emission, shininess, alpha};
    // Parameters the config fixed: ambient and diffuse still carry the base texel,
    // as GL's colour material does on the classic path.
    const glm::vec4 base = texels[MapSlot::base_color];
    if (fixed.ambient) m.ambient = ambient * glm::vec3(base);
    if (fixed.diffuse) m.diffuse = diffuse * glm::vec3(base);
    if (fixed.specular) m.specular = specular;
    if (fixed.emission) m.emission = emission;
    if (fixed.shininess) m.shininess = shininess;
    if (fixed.alpha) m.alpha = alpha * base.a;
    return m;
}

}  // namespace shade
