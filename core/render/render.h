// One frame: vertex stage → setup/clip → binning → per-tile visibility →
// shading, into a linear float RGBA image.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "core/output/image.h"
#include "core/render/non_finite.h"
#include "core/render/plan.h"
#include "core/scene/scene.h"

namespace shade {

struct RenderStats {
    std::uint64_t triangles_in = 0;          ///< instanced triangles submitted
    std::uint64_t triangles_culled = 0;      ///< back-facing, zero-area, clipped away or off screen
    std::uint64_t triangles_clipped = 0;     ///< crossed a clip plane and were cut
    std::uint64_t triangles_rasterised = 0;  ///< screen triangles after clipping
    std::uint64_t fragments = 0;             ///< samples covered (before the depth test)
    std::uint64_t samples_shaded = 0;        ///< visible samples, each shaded once
    NonFiniteCount non_finite;               ///< values replaced in the images (see core/render/non_finite.h)
    double vertex_ms = 0, setup_ms = 0, binning_ms = 0, raster_ms = 0, shade_ms = 0, total_ms = 0;
    double resolve_ms = 0;  ///< CPU time of the resolve, within shade_ms (0 where the kernel resolves as it shades)
    std::string kernel;
    std::string simd_target;  ///< the instruction set the SIMD kernel ran ("AVX3", "AVX2", ...); empty: scalar
};

/// Per-pixel images of the equation's terms and of the geometry, filled when the
/// plan asks for AOVs. Terms are averaged over all samples (a sample that sees the
/// background adds 0), so beauty = Σ terms + fog + (1 − coverage)·f_bg·background
/// at every sample count and background alpha (under the multiply blend, which tints
/// the background per channel, coverage counts the glass's alpha only).
struct AovImages {
    Image ambient, diffuse, specular, emission;  ///< after fog: f times the unfogged term
    Image fog;                      ///< what fog adds: (1 − f)·c_fog (the background's too, when it is fogged)
    std::vector<float> fog_factor;  ///< f of the covered samples, averaged (1: no fog)
    Image normal;                   ///< world-space shading normal, averaged over covered samples
    std::vector<float> depth;       ///< eye-space depth of the nearest covered sample (inf: none)
    std::vector<float> coverage;    ///< how much of the background surfaces hide: covered samples, glass by its alpha
    explicit AovImages(int w = 0, int h = 0)
        : ambient(w, h),
          diffuse(w, h),
          specular(w, h),
          emission(w, h),
          fog(w, h),
          fog_factor(std::size_t(w) * std::size_t(h), 1.0f),
          normal(w, h),
          depth(std::size_t(w) * std::size_t(h), std::numeric_limits<float>::infinity()),
          coverage(std::size_t(w) * std::size_t(h), 0.0f) {}
};

struct RenderResult {
    Image beauty;                     ///< premultiplied linear RGBA
    std::shared_ptr<AovImages> aovs;  ///< when the plan asked for them
    RenderStats stats;
};

/// What rendering the plan would allocate at its peak, in bytes (framebuffer, AOVs,
/// vertex and triangle arrays, per-thread tile buffers, textures with their mip
/// chains (pending ones from their headers), and the output conversions),
/// estimated before anything is allocated.
std::uint64_t estimate_memory(const Scene& scene, const RenderPlan& plan);
/// The textures' share of it: those decoded, and the pending ones the plan reads.
std::uint64_t texture_memory(const Scene& scene, const RenderPlan& plan);

/// Renders the scene as the plan says. Throws RuntimeFailure on allocation failure.
RenderResult render(const Scene& scene, const RenderPlan& plan);

nlohmann::json stats_json(const RenderPlan& plan, const RenderStats& stats);

}  // namespace shade
