// What one frame holds between the stages of core/render/render.cpp and the pixel
// kernels of core/render/kernels.cpp. Internal to the renderer.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/lighting/shading.h"
#include "core/output/image.h"
#include "core/render/plan.h"
#include "core/render/raster.h"
#include "core/scene/scene.h"
#include "core/util/uninitialized.h"

namespace shade {

struct AovImages;  // core/render/render.h: a tile shader writes them when the plan asks

/// What one vertex carries to the pixels. Trivial (no initialisers), so the frame's
/// array is allocated unwritten: the vertex stage writes every field (uv 0, colour 1
/// and fog 1 where the primitive or the frame has none).
struct Varyings {
    glm::vec3 world;
    glm::vec3 normal;
    glm::vec2 uv;
    glm::vec4 color;
    float fog;  ///< fog factor f at the vertex (Gouraud and flat; gl_compat: the fog coordinate)
};

/// The lighting at a vertex, for Gouraud and GL-flat shading: kept apart from
/// Varyings so that a frame lit per pixel does not carry (and first-touch) it. The
/// four terms stay apart: the texture modulates ambient and diffuse only (GL's
/// separate specular colour), and each term is an AOV of its own.
struct VertexLight {
    LightingTerms<float> front;
    LightingTerms<float> back;  ///< two-sided lighting
};

/// A vertex's lighting as the SIMD vertex-lit kernel reads it: each side's terms summed
/// (light_vertices_simd). Trivial, so a large frame's array is allocated unwritten.
struct LitColour {
    glm::vec3 front, back;
};
LitColour lerp(const LitColour& a, const LitColour& b, float t);

/// What a vertex carries for texture maps (normal, metallic-roughness, occlusion,
/// emissive, ...): both uv sets and the world-space tangent frame. Kept apart from
/// Varyings so a frame without maps neither carries nor first-touches it.
struct MapVaryings {
    glm::vec2 uv[2]{glm::vec2(0.0f), glm::vec2(0.0f)};  ///< TEXCOORD_0, TEXCOORD_1
    glm::vec4 tangent{0.0f};  ///< world-space tangent; w the bitangent's sign (mirroring included)
};

Varyings lerp(const Varyings& a, const Varyings& b, float t);
VertexLight lerp(const VertexLight& a, const VertexLight& b, float t);
MapVaryings lerp(const MapVaryings& a, const MapVaryings& b, float t);

/// One primitive of one instance: what its pixels need to know.
struct Draw {
    const Primitive* primitive = nullptr;
    Material material;
    ShadingMode mode = ShadingMode::phong;  ///< the frame's, or the material's override
    const Texture* texture = nullptr;       ///< the classic path's base-colour texture
    /// Evaluated per point through Material::at (maps, transforms, metals): frame.maps
    /// holds its vertices' uv sets and tangents. Vertex-lit modes light its vertices
    /// with a unit material and apply the material per pixel.
    bool mapped = false;
    std::array<const Texture*, map_slot_count> maps{};  ///< per MapSlot; null: empty (white)
    bool normal_mapped = false;                         ///< the normal map perturbs the per-pixel normal
    bool two_sided = false;                             ///< back faces lit with the negated normal
    bool mirrored = false;                              ///< negative determinant: the winding flips
    glm::mat4 world_from_object{1.0f};
    glm::mat3 normal_matrix{1.0f};
    std::uint32_t first_vertex = 0;
};

/// Flat shading's per-triangle lighting (split as in Varyings).
struct Face {
    LightingTerms<float> lit, lit_back;
};

struct Frame {
    const RenderPlan* plan = nullptr;
    glm::dmat4 world_from_clip{1.0};  ///< for the background's view rays
    std::vector<Draw> draws;
    UninitializedVector<Varyings> varyings;  ///< written whole by the vertex stage
    std::vector<VertexLight> lights;         ///< one per varyings entry when a draw is lit per vertex, else empty
    /// Instead of `lights` when the SIMD vertex-lit kernel shades the frame.
    UninitializedVector<LitColour> lit_colours;
    std::vector<MapVaryings> maps;  ///< one per varyings entry when a draw is mapped, else empty
    /// Per varyings entry: the vertex projected once (valid where it was inside every
    /// clip plane), which the triangles index.
    UninitializedVector<ScreenVertex> screen;
    std::vector<Face> faces;
    /// Instead of faces under SIMD vertex lighting (sums), for faces lit at their centroid;
    /// a GL-flat triangle's record names its provoking vertex there instead of a face.
    UninitializedVector<LitColour> face_colours;
    UninitializedVector<TriangleRecord> triangles;  ///< written whole by set-up

    /// Triangle i with its vertices' screen data, as coverage and shading read it.
    ScreenTriangle triangle(std::size_t i) const { return expand_triangle(triangles[i], screen.data()); }
};

/// The last triangle expanded, kept: neighbouring samples mostly see the same one.
class TriangleCache {
public:
    const ScreenTriangle& get(const Frame& frame, std::size_t i) {
        if (i != index_) {
            triangle_ = frame.triangle(i);
            index_ = i;
        }
        return triangle_;
    }

private:
    std::size_t index_ = SIZE_MAX;
    ScreenTriangle triangle_{};
};

/// A transparent surface seen at one sample, in front of the opaque surface there.
struct Fragment {
    std::uint32_t triangle;
    double depth;
};

/// One tile's visibility: per pixel and sample, the opaque triangle that owns it
/// (−1: none), and the transparent fragments to blend over it, in blending order.
struct TileVisibility {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  ///< inclusive pixel bounds
    int samples = 1;
    const std::int32_t* owner = nullptr;  ///< [(y − y0)·tile_size + (x − x0)]·samples + s
    const glm::i64vec2* sample_offsets = nullptr;
    /// Sample k's fragments are fragments[fragment_start[k] .. fragment_start[k + 1]);
    /// null when the frame has no transparent surfaces.
    const Fragment* fragments = nullptr;
    const std::uint32_t* fragment_start = nullptr;
};

/// The alpha of a triangle's surface at a sample: material × base-colour texture ×
/// vertex colour alpha (for MASK's alpha test and BLEND's weight).
float surface_alpha(const Frame& frame, const ScreenTriangle& t, double px, double py);

/// Shades the visible samples of one tile and writes the resolved pixels (and the
/// AOVs, when `aovs` is not null).
/// What a kernel measured of its own stages, in milliseconds of this thread.
struct TileTimes {
    double resolve_ms = 0.0;  ///< the resolve, when the kernel does it apart (0: inside shading)
};
using TileShader = TileTimes (*)(const Frame& frame, const TileVisibility& tile, Image& image, AovImages* aovs);

struct PixelKernel {
    TileShader shade = nullptr;
    std::string name;  ///< the variant, e.g. "phong_blinn_local_tex", "generic_double" or "simd_phong_blinn_local"
    /// The kernel writes the background itself wherever no surface is seen; otherwise
    /// the tile is filled with it first and the kernel writes covered pixels only.
    bool writes_every_pixel = false;
};

/// The SIMD kernel (core/render/kernels_simd.cpp) when the frame's features allow it.
std::optional<PixelKernel> simd_kernel(const Frame& frame, bool aovs);

/// Whether simd_kernel takes the vertex-lit path (Gouraud, flat) for this frame: then the
/// vertex stage lights its vertices in SIMD lanes too (light_vertices_simd).
bool simd_lights_vertices(const Frame& frame, bool aovs);

/// The lighting of `count` vertices of draw `d` in SIMD lanes (core/render/shading_simd.h),
/// within simd_tolerance of the scalar equation: each vertex's terms summed (and under
/// gl_compat clamped to [0, 1], as GL clamps a lit vertex colour); the back face's too
/// when the draw is lit two-sided. With `indices`, the vertices lit are
/// vertices[indices[i]], each written to out[indices[i]]. Each vertex has lanes of its
/// own: its colour is the same whichever vertices are lit beside it.
void light_vertices_simd(const RenderPlan& plan, const Draw& d, const Varyings* vertices, std::size_t count,
                         LitColour* out, const std::uint32_t* indices = nullptr);

/// The kernel specialised for exactly the frame's features (or the generic one
/// when the plan asks for it, the modes are mixed, precision is double, or AOVs
/// are written).
PixelKernel select_kernel(const Frame& frame, bool aovs);

}  // namespace shade
