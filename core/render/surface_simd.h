// The surface at each sample in SIMD lanes, for draws whose material varies over it:
// the uv sets and their screen-space derivatives, the texture maps filtered in lanes
// (bilinear on the one or two mip levels the footprint picks, as Texture::sample), the
// material they make (classic_from_gltf and pbr_surface for metallic-roughness, GL's
// colour material for a lone base texture) and glTF's normal map. The results agree
// with the scalar kernels' within simd_texture_tolerance (tests/render/surface_simd_test.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "core/lighting/brdf.h"
#include "core/lighting/materials.h"
#include "core/render/shading_simd.h"
#include "core/scene/texture.h"

namespace shade {

/// What the maps add to simd_tolerance and simd_gltf_tolerance (relative, per channel):
/// the lanes weigh a sample's uv from float planes, the scalar kernels from double
/// weights, and the two can differ by a few ulps, which move a bilinear lookup by that
/// times the width of the level read in texels, each texel step at most 1: 2⁻²¹ (four
/// ulps of a uv up to 1) times the widest texture's side. Both paths read the same texels.
inline constexpr double simd_map_tolerance(int widest_texture_side) { return 0x1p-21 * widest_texture_side; }

/// Where one read of a texture finds its texels: 8-bit codes (level 0, Texture::codes),
/// or the 16-bit linear mip chain (levels 1…, Texture::mip_store).
struct SimdTextureLevel {
    const std::uint8_t* codes = nullptr;
    const std::uint16_t* mip = nullptr;
};

/// One lookup a draw makes per point: a texture through one uv set and transform, and the
/// channels the slots reading it need (two slots on one texture share its lookup).
struct SimdLookup {
    SimdTextureLevel level0, chain;  ///< level 0's codes; the mip array (null without mips)
    /// Both arrays' texels are `texel_pitch` codes, channel c at code channel_code[c] (−1:
    /// not kept) of each (Texture::texel_pitch: a MipGroup's maps share both arrays).
    std::int32_t texel_pitch = 4;
    int channel_code[4] = {0, 1, 2, 3};
    /// Each level's width, height, row stride (MipLevel::stride) and (levels 1…) first
    /// texel in the chain: each lane reads its own level from one base.
    std::vector<std::int32_t> level_width, level_height, level_stride, level_offset;
    bool power_of_two = false;            ///< level 0's sides are (so every level's are)
    const float* colour_table = nullptr;  ///< level 0's colour codes to linear (sRGB); else code / 255
    bool srgb = false;
    Wrap wrap_s = Wrap::repeat, wrap_t = Wrap::repeat;
    bool mipmaps = true;
    int texcoord = 0;
    bool transformed = false;
    glm::mat3 transform{1.0f};
    unsigned channels = 0;  ///< bit c: channel c (R, G, B, A) is read
};

/// Whether the lanes sample `t` as Texture::sample does: 8-bit codes and linear filters
/// (a nearest filter's texel can flip on an ulp of uv, which no tolerance covers).
bool lanes_sample(const Texture& t);
SimdLookup lookup_of(const Texture& t, int texcoord, const TextureSlot* slot, unsigned channels);

enum class SurfaceKind : std::uint8_t {
    constant,            ///< no map: the material's factors
    base_texture,        ///< GL's colour material: ambient and diffuse times the texel (glTF: the base)
    metallic_roughness,  ///< every map through the mapping (Material::at), no parameter fixed
};

/// The map slots the lanes read (metallic-roughness without KHR_materials_specular).
enum SurfaceSlot { surface_base, surface_metallic_roughness, surface_normal, surface_occlusion, surface_emissive };
inline constexpr int surface_slot_count = 5;

/// A draw's material as the lanes evaluate it at each point.
struct SimdSurfaceDraw {
    SurfaceKind kind = SurfaceKind::constant;
    /// constant and base_texture: the classic parameters and the glTF inputs of the factors.
    ClassicMaterial classic;
    PbrSurface<float> pbr;
    /// metallic_roughness: the factors the texels multiply.
    GltfMaterialInputs inputs;
    glm::vec3 f0_classic{0.04f};  ///< min(0.04 · specular colour, 1) · specular weight
    bool normal_mapped = false;
    std::vector<SimdLookup> lookups;
    int lookup_of_slot[surface_slot_count] = {-1, -1, -1, -1, -1};
    /// The lookups in groups that read the same texels' places (one uv set and transform,
    /// textures of one size and sampler): a group finds its levels and corners once.
    std::vector<std::vector<int>> footprints;
};

/// Groups a draw's lookups into its footprints.
void group_footprints(SimdSurfaceDraw& draw);

/// Per triangle of a tile, beside its SimdTriangles entry (same index; there its normals
/// are left unflipped): the uv sets and tangents at its vertices, which side is lit, its draw.
struct SimdSurfaceTriangles {
    std::size_t count = 0;
    std::vector<float> uv[2][3][2];    ///< [set][vertex][u, v]
    std::vector<float> tangent[3][4];  ///< [vertex][x, y, z, w]
    std::vector<float> flip;           ///< −1 where a two-sided triangle shows its back
    std::vector<std::int32_t> draw;    ///< index into the tile's SimdSurfaceDraws
    void clear() { count = 0; }
    std::int32_t push(const glm::vec2 (&uv)[2][3], const glm::vec4 (&tangent)[3], bool back, std::int32_t draw);
};

/// What the frame's surface draws read, so lanes skip the rest: the second uv set, tangents.
struct SurfaceNeeds {
    bool second_uv = false, tangents = false;
};

/// Each sample's point (position; normal, normal-mapped and negated on a lit back face)
/// and material (materials.per_point, the fields `brdf` reads), ready for shade_points.
void surface_points(const SimdSamples& samples, const SimdTriangles& triangles, const SimdSurfaceTriangles& surface,
                    const std::vector<SimdSurfaceDraw>& draws, SurfaceNeeds needs, Brdf brdf, SimdPoints& points,
                    SimdMaterials& materials);

/// Texture::sample in lanes over arrays padded to a multiple of simd_max_lanes: RGBA of
/// each point to out[c] (tests).
void sample_lookup(const SimdLookup& lookup, const float* u, const float* v, const float* dudx, const float* dvdx,
                   const float* dudy, const float* dvdy, std::size_t count, float* const out[4]);

}  // namespace shade
