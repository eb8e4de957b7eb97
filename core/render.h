// One frame: vertex stage → setup/clip → binning → per-tile visibility →
// shading, into a linear float RGBA image.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "core/image.h"
#include "core/plan.h"
#include "core/scene.h"

namespace shade {

struct RenderStats {
    std::uint64_t triangles_in = 0;         ///< instanced triangles submitted
    std::uint64_t triangles_culled = 0;     ///< back-facing, zero-area, clipped away or off screen
    std::uint64_t triangles_clipped = 0;    ///< crossed a clip plane and were cut
    std::uint64_t triangles_rasterised = 0; ///< screen triangles after clipping
    std::uint64_t fragments = 0;            ///< samples covered (before the depth test)
    std::uint64_t samples_shaded = 0;       ///< visible samples, each shaded once
    double vertex_ms = 0, setup_ms = 0, raster_ms = 0, shade_ms = 0, total_ms = 0;
    std::string kernel;
};

struct RenderResult {
    Image beauty;
    RenderStats stats;
};

/// Renders the scene as the plan says. Throws RuntimeFailure on allocation failure.
RenderResult render(const Scene& scene, const RenderPlan& plan);

nlohmann::json stats_json(const RenderPlan& plan, const RenderStats& stats);

}  // namespace shade
