// The lighting equation of core/lighting/shading.h over many points at once, in SIMD lanes
// through Google Highway with run-time dispatch: one binary runs AVX-512, AVX2,
// SSE4 or SSE2, whichever the CPU has. Same equation and terms; the per-light sums
// are taken before the material multiplies them, and x^e is exp(e·ln x) (Highway's
// contrib/math), so results agree with the scalar reference within
// simd_tolerance, not to the bit. Directional, point and spot lights.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/lighting/brdf.h"
#include "core/lighting/environment.h"
#include "core/lighting/shading.h"

namespace shade {

/// |simd − scalar| ≤ simd_tolerance(e) · max(1, |scalar|) per channel for a shininess e,
/// pinned by tests/render/shading_simd_test.cpp on every target the CPU supports: 2e-5, plus
/// what two ulps of n·h (or r·v) make of x^e, e·2⁻²² relative. The second term is the
/// exponent's conditioning, not an error of either kernel: they round n·h differently
/// (fused multiply-adds), and at e = 1e6 two ulps move a highlight's peak by 24 %.
inline constexpr double simd_tolerance(double shininess) { return 2e-5 + shininess * 2.384185791015625e-07; }

/// The same bound for `brdf: gltf` and the environment's lookups, at a material's
/// roughness: |simd − scalar| ≤ this · max(1, |scalar|) per channel, pinned by the same
/// test on every target. 1e-4 for the lookups (Highway's atan and acos and fused
/// multiply-adds move a texture coordinate by a few ulps; the worst seen, beside a 500×
/// brighter sun texel, was 3.4e-5), plus the GGX lobe's conditioning: two ulps of n·h
/// (2.4e-7) times |d ln D / d(n·h)| ≤ 4/α², which near a smooth surface's highlight of a
/// light is no agreement at all (a mirror's is a spike of 1/(π·1e-8)).
inline constexpr double simd_gltf_tolerance(double roughness) {
    const double alpha = roughness * roughness, a2 = alpha * alpha;
    return 1e-4 + 2.384185791015625e-07 * 4.0 / (a2 > 1e-8 ? a2 : 1e-8);
}

/// Lanes are at most this wide (AVX-512 floats): point arrays are padded to a multiple.
inline constexpr std::size_t simd_max_lanes = 16;
/// Rows past the last triangle of a tile's SoA triangle arrays: the lanes read up to two
/// vectors from any slot (lanes-inl.h's fetch_triangle_fields).
inline constexpr std::size_t lane_table_padding = 2 * simd_max_lanes;
/// The rows such an array grows to when `count` rows and the padding fill it.
inline std::size_t grown_rows(std::size_t count) { return std::max<std::size_t>(64, 2 * count) + lane_table_padding; }

/// Surface points, structure of arrays, `count` used and padded with valid points to
/// a multiple of simd_max_lanes. n need not be unit length (zero: lit by ambient and
/// emission only, as safe_normalize gives).
struct SimdPoints {
    std::size_t count = 0;
    std::vector<float> px, py, pz, nx, ny, nz;
    std::vector<std::int32_t> material;  ///< index into SimdMaterials

    void clear() {
        count = 0;
        px.clear(), py.clear(), pz.clear(), nx.clear(), ny.clear(), nz.clear(), material.clear();
    }
    void push(const glm::vec3& p, const glm::vec3& n, std::int32_t m);
    /// Pads to a multiple of simd_max_lanes with copies of the last point.
    void pad();
};

/// Samples of a tile to interpolate and shade: the sample position in the tile's own
/// coordinates (pixels from its corner) and the triangle it sees (SimdTriangles); the
/// caller pads the arrays past `count` to a multiple of simd_max_lanes.
struct SimdSamples {
    std::size_t count = 0;
    std::vector<float> x, y;
    std::vector<std::int32_t> triangle;
};

/// The triangles a tile's samples see: the perspective-correct weights at (x, y) are
/// q_k / Σ q with q_k = a_k·x + b_k·y + c_k (edge functions times 1/w), and the
/// vertices' world positions and normals (already negated for lit back faces).
struct SimdTriangles {
    std::size_t count = 0;  ///< triangles held: the arrays only grow, so a tile's pushes are plain stores
    std::vector<float> a[3], b[3], c[3];
    std::vector<float> world[3][3], normal[3][3];  ///< [vertex][axis]
    std::vector<std::int32_t> material;
    void clear() { count = 0; }
    /// A triangle's corners and material; its planes are written after (triangle_planes).
    std::int32_t push(const glm::vec3 (&world)[3], const glm::vec3 (&normal)[3], std::int32_t material);
    /// Holds n triangles, their rows (and the padding) to be written by index.
    void set_count(std::size_t n);
};

/// The triangles of a tile lit per vertex (Gouraud, and flat as three equal colours):
/// the same weight planes as SimdTriangles and each vertex's colour, the sum of its
/// lighting terms (the back face's where a two-sided triangle shows its back).
struct SimdColourTriangles {
    std::size_t count = 0;
    std::vector<float> a[3], b[3], c[3];
    std::vector<float> colour[3][3];  ///< [vertex][channel]
    void clear() { count = 0; }
    std::int32_t push(const glm::vec3 (&colour)[3]);  ///< its planes are written after, as SimdTriangles'.
    /// A flat triangle of a frame shaded flat throughout: its one colour (colour[0]), no planes.
    std::int32_t push_flat(const glm::vec3& colour);
};

/// Materials, structure of arrays (GL colour material already applied), with their
/// glTF inputs for `brdf: gltf` (core/lighting/brdf.h's PbrSurface).
/// per_point: row i is point i's material (the points' `material` is not read), the
/// arrays as long as the points', each written only where the lighting model reads it.
struct SimdMaterials {
    std::vector<float> ambient[3], diffuse[3], specular[3], emission[3], shininess;
    std::vector<float> base[3], f0[3], metallic, roughness, specular_weight, occlusion;
    bool per_point = false;
    std::size_t size() const { return shininess.size(); }
    void clear();
    std::int32_t push(const glm::vec3& ambient, const glm::vec3& diffuse, const glm::vec3& specular,
                      const glm::vec3& emission, float shininess, const PbrSurface<float>& pbr = {});
};

/// A light as the scalar equation takes it (directional, point or spot; cosines and
/// the infinite viewer's half vector precomputed): both paths read the same numbers.
using SimdLight = PreparedLight<float>;

struct SimdLighting {
    std::vector<SimdLight> lights;  ///< in the scalar equation's order: directional, point, spot
    glm::vec3 global_ambient{0.2f}, eye{0.0f}, view_direction{0.0f, 0.0f, 1.0f};
    SpecularModel specular = SpecularModel::blinn;
    bool local_viewer = true;
    bool clamp = false;         ///< gl_compat: each channel of the colour clamped to 1
    Brdf brdf = Brdf::classic;  ///< gltf: core/lighting/brdf.h's model, always viewed from the eye
    /// The environment's light: a_global under classic, the split sum under gltf.
    const Environment* environment = nullptr;
    bool orthographic = false;  ///< gltf's view vector: the view direction, not toward the eye
    /// Every light's colours are finite: then a light's term that is 0 in every lane
    /// (unlit, outside its cone) is +0 · colour, adds nothing to a sum (the sums start at
    /// +0, so never hold −0), and is skipped.
    bool finite_colours = true;
};

/// The colour at each point (emission + ambient + Σ lights), written to r, g, b
/// (each at least points.px.size() floats).
void shade_points(const SimdPoints& points, const SimdMaterials& materials, const SimdLighting& lighting, float* r,
                  float* g, float* b);

/// Interpolates each sample's position and normal on its triangle, then shade_points.
void shade_samples(const SimdSamples& samples, const SimdTriangles& triangles, const SimdMaterials& materials,
                   const SimdLighting& lighting, float* r, float* g, float* b);

/// Interpolates each sample's colour on its triangle, perspective-correct, as the scalar
/// Gouraud and flat kernels do term by term (here the terms' sum: within simd_tolerance(0)
/// of them); `clamp` (gl_compat) holds each channel at most 1.
void shade_vertex_lit_samples(const SimdSamples& samples, const SimdColourTriangles& triangles, bool clamp, float* r,
                              float* g, float* b);

/// Each sample the colour of its flat triangle (SimdColourTriangles::push_flat): no
/// weights to find, so a frame shaded flat throughout costs less than one interpolated.
void shade_flat_samples(const SimdSamples& samples, const SimdColourTriangles& triangles, bool clamp, float* r,
                        float* g, float* b);

/// The visible samples of one row of a tile at one sample per pixel: for each
/// owners[x] ≥ 0 (x < width), in order, its owner to ids, x + 0.5 to xs and y to ys.
/// Each output must have room for width + simd_max_lanes entries past what it holds
/// (whole vectors are stored), and owners for whole vectors past width. Returns how
/// many.
std::size_t collect_visible(const std::int32_t* owners, int width, float y, float* xs, float* ys, std::int32_t* ids);

/// Replaces ids[0 .. count) (frame triangle indices) with slot_of[id], in lanes; an id
/// whose slot is still −1 is seen for the first time: it gets the next slot (seen's
/// size, in sample order) and joins `seen`. ids must have room for whole vectors past
/// count.
void number_samples(std::int32_t* ids, std::size_t count, std::int32_t* slot_of, std::vector<std::int32_t>& seen);

/// A tile row's sample entries at several samples per pixel (entry k: pixel k / samples,
/// sample k % samples): each one's x in the tile, its y offset in the pixel, its pixel's
/// column; laid out once for a frame's pattern (padded for whole vectors).
struct SampleEntries {
    static constexpr int tile_width = 64;  ///< core/render/raster.h's tile_size
    std::vector<float> x, y;
    std::vector<std::int32_t> pixel;
    void prepare(int samples, const float* offset_x, const float* offset_y);

private:
    int samples_ = 0;
};

/// collect_visible at several samples per pixel: for each owners[k] ≥ 0 (k < entries,
/// whole vectors past it readable), in order, its owner to ids, its x to xs, y plus its
/// offset to ys and pixel_row plus its column to pixels. The outputs need room for whole
/// vectors past what they hold. Returns how many.
std::size_t collect_visible_samples(const std::int32_t* owners, std::size_t entries, const SampleEntries& entry,
                                    float y, std::int32_t pixel_row, float* xs, float* ys, std::int32_t* ids,
                                    std::int32_t* pixels);

/// shade_points with the scalar reference of core/lighting/shading.h, point by point (tests).
void shade_points_scalar(const SimdPoints& points, const SimdMaterials& materials, const SimdLighting& lighting,
                         float* r, float* g, float* b);

/// The SIMD kernels' x^e (x in [0, 1], e ≥ 0, 0^0 = 1) on arrays padded to a multiple
/// of simd_max_lanes: exp(e·ln x) with Highway's Exp and Log. Its error against the
/// exact power is within simd_pow_relative_error wherever x^e ≥ 1e-30 (tested over
/// e from 0 to 1e6 and x from 0 to 1); smaller results are within 1e-30 absolute.
void simd_pow(const float* x, const float* e, float* out, std::size_t count);

/// The relative error of the SIMD kernels' x^e against x^e computed exactly from the
/// same float inputs: ln x has 4 ulp, multiplied by e·ln x ≥ −69 (down to 1e-30) and
/// then by exp (1 ulp).
inline constexpr double simd_pow_relative_error = 3e-5;

/// The target shade_points runs on this CPU, e.g. "AVX3" (AVX-512), "AVX2", "SSE4".
std::string simd_target();

/// Every target compiled in that this CPU runs (tests run each).
std::vector<std::int64_t> simd_targets_available();
std::string simd_target_name(std::int64_t target);
/// Makes shade_points use `target` (0: the best again). For tests.
void use_simd_target(std::int64_t target);

}  // namespace shade
