#include "core/materials.h"

#include <algorithm>

namespace shade {

Material material_from_metallic_roughness(const MetallicRoughness& mr) {
    Material m;
    const glm::vec3 base(mr.base_color);
    const float metallic = std::clamp(mr.metallic, 0.0f, 1.0f);
    m.diffuse = base * (1.0f - metallic);
    m.ambient = m.diffuse;
    m.specular = glm::mix(glm::vec3(0.04f), base, metallic);
    const float alpha = std::clamp(mr.roughness, 0.0f, 1.0f) * std::clamp(mr.roughness, 0.0f, 1.0f);
    // α → 0 would give an infinite exponent; the clamp keeps a mirror finite.
    const float shininess = alpha > 0.0f ? 2.0f / (alpha * alpha) - 2.0f : max_mapped_shininess;
    m.shininess = std::clamp(shininess, 0.0f, max_mapped_shininess);
    m.emission = mr.emissive * mr.emissive_strength;
    m.alpha = mr.base_color.a;
    return m;
}

}  // namespace shade
