// Light from everywhere: an equirectangular HDR image of the radiance around the scene
// (`environment:` in the config; docs/lighting.md, "Environment light"), prepared once
// for both models:
//   classic  the lecture's ambient term with the constant a_global replaced by the
//            environment's irradiance over π at the normal, E(n)/π, so a uniform
//            environment of radiance L is exactly `ambient: L`;
//   gltf     the split sum of Karis and Filament: diffuse from E(n)/π, specular from
//            the radiance prefiltered by the GGX lobe at the reflected direction times
//            (F0·A + F90·B) from a table of the lobe's integral over n·v and roughness.
// E(n) comes from the image's projection on 9 spherical harmonics (Ramamoorthi and
// Hanrahan 2001). Directions: +y up, the top row straight up; the image's centre column
// looks along −z (glTF's forward), the column at three quarters along +x, the edges along
// +z. `rotation` turns the environment about +y, counter-clockwise seen from above.
#pragma once

#include <array>
#include <cstddef>
#include <numbers>
#include <vector>

#include <glm/glm.hpp>

namespace shade {

/// Linear RGB radiance in equirectangular layout, row 0 at the top (+y).
struct EquirectImage {
    int width = 0, height = 0;
    std::vector<glm::vec3> texels;
    const glm::vec3& at(int x, int y) const { return texels[std::size_t(y) * std::size_t(width) + std::size_t(x)]; }
};

/// The image at half its width and height, each texel the mean of the four it covers.
EquirectImage half_size(const EquirectImage& image);

/// Where a unit direction lands in an equirectangular image, u and v in [0, 1].
glm::dvec2 direction_to_uv(const glm::dvec3& d);
/// The unit direction of (u, v).
glm::dvec3 uv_to_direction(double u, double v);

/// The split sum's second factor: ∫ of the GGX lobe's (1 − F_c, F_c) weights over the
/// hemisphere for n·v and roughness, so a surface reflects L·(F0·A + F90·B).
glm::dvec2 integrate_dfg(double n_dot_v, double roughness, int samples);

// The real SH basis's constants, exactly: 1/(2√π), √3/(2√π), √15/(2√π), √5/(4√π), √15/(4√π).
inline constexpr double sh_sqrt5 = 2.0 * std::numbers::phi - 1.0;
inline constexpr double sh_c0 = 0.5 * std::numbers::inv_sqrtpi,
                        sh_c1 = 0.5 * std::numbers::sqrt3 * std::numbers::inv_sqrtpi,
                        sh_c2 = 0.5 * std::numbers::sqrt3 * sh_sqrt5 * std::numbers::inv_sqrtpi,
                        sh_c3 = 0.25 * sh_sqrt5 * std::numbers::inv_sqrtpi,
                        sh_c4 = 0.25 * std::numbers::sqrt3 * sh_sqrt5 * std::numbers::inv_sqrtpi;

struct EnvironmentOptions {
    float intensity = 1.0f;
    float rotation_deg = 0.0f;
    int specular_samples = 128;  ///< GGX samples per texel of each prefiltered level
    int specular_size = 128;     ///< width of the first prefiltered level (then halved)
};

class Environment {
public:
    Environment() = default;
    /// Prepares `radiance` (scaled by the intensity): its SH9 projection, the source's
    /// mip chain, the GGX-prefiltered levels and the DFG table.
    Environment(const EquirectImage& radiance, const EnvironmentOptions& options);

    /// E(n)/π: the irradiance at a surface facing n, over π (a uniform L gives L).
    glm::vec3 irradiance_over_pi(const glm::vec3& n) const;
    /// The radiance seen along d (the background), bilinear in the source.
    glm::vec3 radiance(const glm::vec3& d) const;
    /// The radiance prefiltered by the GGX lobe of `roughness` about d.
    glm::vec3 prefiltered(const glm::vec3& d, float roughness) const;
    /// (A, B) of the split sum at n·v and roughness, from the table.
    glm::vec2 dfg(float n_dot_v, float roughness) const;

    /// What the SIMD lookups read (core/render/shading_simd.cpp): the convolved SH
    /// coefficients (E(n)/π = Σ sh_k Y_k(n)), each roughness level's image, the DFG table
    /// and the rotation.
    const std::array<glm::vec3, 9>& sh() const { return sh_; }
    const EquirectImage& level(int k) const { return k == 0 ? mips_[0] : prefiltered_[std::size_t(k)]; }
    const std::vector<glm::vec2>& dfg_table() const { return dfg_; }
    float cos_rotation() const { return cos_rotation_; }
    float sin_rotation() const { return sin_rotation_; }

    static constexpr int prefiltered_levels = 6;  ///< roughness 0, 0.2, ..., 1
    static constexpr int dfg_size = 32;

private:
    glm::vec3 local(const glm::vec3& d) const;  ///< a world direction in the image's frame
    glm::vec2 uv_of(const glm::vec3& d) const;  ///< where a world direction lands in the image

    std::array<glm::vec3, 9> sh_{};           ///< radiance's SH coefficients (RGB), scaled
    std::vector<EquirectImage> mips_;         ///< the source, halved level by level
    std::vector<EquirectImage> prefiltered_;  ///< per roughness level; [0] empty: level 0 is mips_[0]
    std::vector<glm::vec2> dfg_;              ///< dfg_size², n·v along x, roughness along y
    float cos_rotation_ = 1.0f, sin_rotation_ = 0.0f;
};

}  // namespace shade
