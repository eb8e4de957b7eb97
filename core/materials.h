// The lecture's material (ambient, diffuse, specular, emission, shininess) and
// the documented mapping from glTF's metallic-roughness parameters onto it.
#pragma once

#include <string>

#include <optional>

#include <glm/glm.hpp>

#include "core/shading_model.h"

namespace shade {

enum class AlphaMode { opaque, mask, blend };

struct Material {
    std::string name;
    // GL's defaults (OpenGL 2.1, table 6.11).
    glm::vec3 ambient{0.2f};
    glm::vec3 diffuse{0.8f};
    glm::vec3 specular{0.0f};
    glm::vec3 emission{0.0f};
    float shininess = 0.0f;
    float alpha = 1.0f;

    AlphaMode alpha_mode = AlphaMode::opaque;
    float alpha_cutoff = 0.5f;
    bool double_sided = false;

    std::optional<ShadingMode> shading;  ///< overrides the frame's mode for this material

    int base_color_texture = -1;  ///< index into Scene::textures
    int base_color_texcoord = 0;  ///< which TEXCOORD_n the texture reads
};

/// glTF metallic-roughness inputs, as they appear in the file.
struct MetallicRoughness {
    glm::vec4 base_color{1.0f};
    float metallic = 1.0f;
    float roughness = 1.0f;
    glm::vec3 emissive{0.0f};
    float emissive_strength = 1.0f;
};

/// The mapping (see docs/materials.md):
///   diffuse   = base.rgb · (1 − metallic)
///   ambient   = diffuse  (so the global ambient lights the base colour, as GL's
///               colour material AMBIENT_AND_DIFFUSE does)
///   specular  = mix(0.04, base.rgb, metallic)   (the Fresnel reflectance at normal incidence)
///   shininess = 2/α² − 2 with α = roughness², clamped to [0, 10000]
///               (the Blinn-Phong exponent whose lobe matches Beckmann roughness α)
///   emission  = emissive · emissive_strength
///   alpha     = base.a
Material material_from_metallic_roughness(const MetallicRoughness& mr);

/// OpenGL's range for shininess and the spot exponent: [0, 128] (gl_compat clamps to it).
inline constexpr float gl_max_exponent = 128.0f;

/// Upper end of the shininess range the mapping produces (roughness → 0).
inline constexpr float max_mapped_shininess = 10000.0f;

}  // namespace shade
