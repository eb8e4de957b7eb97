// The lecture's material (ambient, diffuse, specular, emission, shininess) and
// the documented mapping from glTF's materials onto it (docs/lighting.md,
// "glTF materials"): metallic-roughness, KHR_materials_pbrSpecularGlossiness,
// KHR_materials_specular, emission with KHR_materials_emissive_strength, and the
// texture maps that vary those inputs over a surface.
#pragma once

#include <array>
#include <optional>
#include <string>

#include <glm/glm.hpp>

#include "core/lighting/shading_model.h"

namespace shade {

enum class AlphaMode { opaque, mask, blend };

/// The glTF texture slots a material can fill. Colour slots hold sRGB-encoded
/// texels, the rest linear data (glTF 2.0, 3.9.6 and the extensions).
enum class MapSlot {
    base_color,           ///< RGBA sRGB (spec-gloss: diffuseTexture)
    metallic_roughness,   ///< linear: G roughness, B metallic
    normal,               ///< linear: tangent-space normal, (2·t − 1)·(scale, scale, 1)
    occlusion,            ///< linear: R, blended by strength
    emissive,             ///< RGB sRGB
    specular_glossiness,  ///< RGB sRGB specular colour, A linear glossiness
    specular,             ///< KHR_materials_specular specularTexture: A linear
    specular_color,       ///< KHR_materials_specular specularColorTexture: RGB sRGB
};
inline constexpr int map_slot_count = 8;
const char* to_string(MapSlot slot);
/// Whether a slot's texels are colours (sRGB-decoded) or data (used as stored).
bool slot_is_srgb(MapSlot slot);
/// The channels of a slot's texels the mapping below reads (bit c: R, G, B, A): the base
/// colour's alpha only where the material's alpha is read (it blends or masks).
constexpr unsigned slot_channels(MapSlot slot, bool alpha_read) {
    switch (slot) {
        case MapSlot::base_color:
            return alpha_read ? 0b1111u : 0b0111u;
        case MapSlot::metallic_roughness:
            return 0b0110u;  // G roughness, B metallic
        case MapSlot::occlusion:
            return 0b0001u;
        case MapSlot::specular:
            return 0b1000u;
        case MapSlot::normal:
        case MapSlot::emissive:
        case MapSlot::specular_color:
            return 0b0111u;
        case MapSlot::specular_glossiness:
        default:
            return 0b1111u;
    }
}

/// One filled texture slot: which texture, which TEXCOORD_n, and its
/// KHR_texture_transform (uv' = M·(u, v, 1)).
struct TextureSlot {
    int texture = -1;  ///< index into Scene::textures; -1: empty
    int texcoord = 0;
    bool transformed = false;
    glm::mat3 uv_transform{1.0f};

    bool used() const { return texture >= 0; }
};

/// KHR_texture_transform's matrix: translation · rotation · scale, the rotation
/// counter-clockwise in uv by `rotation` radians (the extension's GLSL).
glm::mat3 texture_transform(glm::vec2 offset, float rotation, glm::vec2 scale);

enum class Workflow { metallic_roughness, specular_glossiness, unlit };

/// The glTF inputs a material is made from, as the file gives them: what the
/// maps vary per surface point.
struct GltfMaterialInputs {
    Workflow workflow = Workflow::metallic_roughness;
    glm::vec4 base_color{1.0f};  ///< baseColorFactor (spec-gloss: diffuseFactor)
    float metallic = 1.0f;
    float roughness = 1.0f;          ///< spec-gloss: 1 − glossinessFactor
    glm::vec3 specular_color{1.0f};  ///< KHR_materials_specular specularColorFactor; spec-gloss: specularFactor
    float specular_weight = 1.0f;    ///< KHR_materials_specular specularFactor
    glm::vec3 emissive{0.0f};        ///< emissiveFactor · emissive strength
    float normal_scale = 1.0f;
    float occlusion_strength = 1.0f;
    std::array<TextureSlot, map_slot_count> maps{};

    const TextureSlot& map(MapSlot s) const { return maps[std::size_t(s)]; }
    TextureSlot& map(MapSlot s) { return maps[std::size_t(s)]; }
};

/// The lecture's parameters at one surface point (before lighting), GL's defaults
/// (OpenGL 2.1, table 6.11) unless set.
struct ClassicMaterial {
    glm::vec3 ambient{0.2f}, diffuse{0.8f}, specular{0.0f}, emission{0.0f};
    float shininess = 0.0f;
    float alpha = 1.0f;
};

/// Texels sampled from a material's slots at one point (white where a slot is empty,
/// so an empty slot changes nothing).
struct MapTexels {
    std::array<glm::vec4, map_slot_count> texel;
    MapTexels() { texel.fill(glm::vec4(1.0f)); }
    const glm::vec4& operator[](MapSlot s) const { return texel[std::size_t(s)]; }
    glm::vec4& operator[](MapSlot s) { return texel[std::size_t(s)]; }
};

/// The mapping, per point (docs/lighting.md has it with its reasons):
/// metallic-roughness
///   base      = baseColorFactor ⊗ base texel (⊗ COLOR_0, applied by the caller)
///   metallic  = metallicFactor · B,   roughness = roughnessFactor · G,   α = roughness²
///   f0        = min(0.04 · specularColor ⊗ specularColor texel, 1) · specular · specular texel A
///   shininess = 2/α² − 2, clamped to [0, 10000] (the Blinn-Phong exponent whose
///               lobe matches Beckmann roughness α)
///   specular  = mix(f0, base.rgb, metallic) · (1 − α)
///   diffuse   = base.rgb · (1 − metallic · (1 − α))
///               (a metal's reflectance spread by roughness: the share α of it
///               that a lobe this wide scatters like a diffuse surface is diffuse,
///               so a rough metal is its colour, not a constant highlight)
///   ambient   = diffuse + metallic · specular   (a metal returns light from
///               everywhere by its lobe too)
/// specular-glossiness
///   s = specularFactor ⊗ texel.rgb,  roughness = 1 − glossinessFactor · texel.a
///   specular  = s · (1 − α),   diffuse = diffuseFactor.rgb ⊗ base texel · (1 − max(s)) + α · s
///   ambient   = diffuse + specular
/// unlit: emission = base.rgb, nothing else.
/// All: ambient ·= 1 + strength · (occlusion R − 1) (the lecture's ambient is the
///   term standing for light from everywhere: occlusion belongs to it);
///   emission  = emissive ⊗ emissive texel,   alpha = base.a
ClassicMaterial classic_from_gltf(const GltfMaterialInputs& in, const MapTexels& texels);

/// Roughness ∈ [0, 1] to the Blinn-Phong exponent (2/α² − 2, α = roughness²).
float shininess_from_roughness(float roughness);

/// glTF 2.0's core material inputs without maps (metallic-roughness), kept for
/// callers that have only the factors.
struct MetallicRoughness {
    glm::vec4 base_color{1.0f};
    float metallic = 1.0f;
    float roughness = 1.0f;
    glm::vec3 emissive{0.0f};
    float emissive_strength = 1.0f;
};

/// The classic material of factors alone (every slot empty).
struct Material;
Material material_from_metallic_roughness(const MetallicRoughness& mr);
/// A material from glTF inputs: the classic parameters of its factors (every map
/// white), the inputs kept for the maps.
Material material_from_gltf(const GltfMaterialInputs& in);

/// Which classic parameters a config has fixed (they then win over what the
/// glTF inputs and maps would give).
struct FixedParameters {
    bool ambient = false, diffuse = false, specular = false, emission = false, shininess = false, alpha = false;
    bool any() const { return ambient || diffuse || specular || emission || shininess || alpha; }
};

/// The classic parameters (for a glTF material: the mapping of its factors, every map
/// white; the maps vary them per point) and what the rasteriser needs besides.
struct Material : ClassicMaterial {
    std::string name;

    AlphaMode alpha_mode = AlphaMode::opaque;
    float alpha_cutoff = 0.5f;
    bool double_sided = false;  ///< glTF: not culled, and lit two-sided unless the config says otherwise

    std::optional<ShadingMode> shading;  ///< overrides the frame's mode for this material

    /// The base-colour texture as GL's colour material uses it (modulating ambient
    /// and diffuse): the classic path, for materials that need no other map.
    int base_color_texture = -1;  ///< index into Scene::textures
    int base_color_texcoord = 0;  ///< which TEXCOORD_n the texture reads

    /// The glTF inputs; set for every glTF material (empty for GL's default one).
    std::optional<GltfMaterialInputs> gltf;
    FixedParameters fixed;  ///< set by config overrides

    /// False when the classic path is exact for this material: at most a base-colour
    /// texture without a transform, on a metallic-roughness dielectric (metallic 0)
    /// or with the specular fixed by the config. Otherwise every point is evaluated through
    /// classic_from_gltf.
    bool needs_maps() const;
    bool has_map(MapSlot s) const { return gltf && gltf->map(s).used(); }

    /// The classic parameters at a point with these texels (fixed ones kept).
    ClassicMaterial at(const MapTexels& texels) const;

    /// Whether the specular colour is non-zero at some point of a surface evaluated with
    /// the maps: the factors', or what the maps can make of them (a metallic-roughness
    /// texel can take roughness to 0). What a render that reads no maps sees is `specular`.
    bool specular_with_maps() const;
};

/// OpenGL's range for shininess and the spot exponent: [0, 128] (gl_compat clamps to it).
inline constexpr float gl_max_exponent = 128.0f;

/// Upper end of the shininess range the mapping produces (roughness → 0).
inline constexpr float max_mapped_shininess = 10000.0f;

}  // namespace shade
