// The four frames shade_vs_mesa and shade_bench measure (issue 15's table): 1920×1080,
// per-pixel Blinn-Phong in gl_compat mode, a UV sphere of ~100k and ~1M triangles, 1
// and 4 lights, 2 threads; and the table of a frame's stages.
#pragma once

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "core/config/config.h"
#include "core/render/plan.h"
#include "core/render/render.h"
#include "core/scene/meshes.h"

namespace shade::bench {

inline constexpr const char* one_light = "lights: [{type: directional, direction: [-1, -0.5, -1]}]\n";
inline constexpr const char* four_lights =
    "lights:\n"
    "  - {type: directional, direction: [-1, -0.5, -1], diffuse: [0.6, 0.6, 0.6]}\n"
    "  - {type: point, position: [2, 1, 2], diffuse: [0.3, 0.4, 0.9], attenuation: {constant: 1, linear: 0.1, "
    "quadratic: 0}}\n"
    "  - {type: point, position: [-2, 0.5, 1.5], diffuse: [0.8, 0.4, 0.2], attenuation: {constant: 1, linear: 0, "
    "quadratic: 0.1}}\n"
    "  - {type: spot, position: [0, 3, 1], direction: [0, -1, -0.3], spot: {exponent: 10, cutoff: 35}}\n";

/// The sphere of the table: 224 segments and rings give 99,904 triangles, 708 give 1,001,112.
inline Scene sphere(int segments) {
    Material m;
    m.ambient = glm::vec3(0.35f, 0.25f, 0.15f);
    m.diffuse = glm::vec3(0.7f, 0.5f, 0.3f);
    m.specular = glm::vec3(0.5f);
    m.shininess = 40.0f;
    return scene_of(make_uv_sphere(segments, segments, 1.0f), m);
}

inline RenderPlan plan_for(const Scene& scene, const char* lights, int threads = 2, const char* mode = "phong") {
    const std::string yaml = "gl_compat: true\nthreads: " + std::to_string(threads) +
                             "\nimage: {width: 1920, height: 1080}\n"
                             "camera: {eye: [0, 0.3, 2.6], target: [0, 0, 0]}\n"
                             "shading: {mode: " +
                             std::string(mode) + ", specular: blinn, local_viewer: true}\n" + lights;
    return make_plan(scene, parse_config(yaml, "bench.yaml"));
}

inline constexpr int sphere_segments[] = {224, 708};

inline double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

/// The stages of the median frame: vertex, set-up and binning are wall time;
/// coverage, shading and resolve CPU time over all threads ÷ threads; other what the
/// split misses (threads starting, the frame's arrays).
inline const char* stage_header =
    "| triangles | lights | vertex ms | set-up ms | binning ms | coverage ms | shade ms | resolve ms | other ms | "
    "frame ms |\n"
    "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";

inline std::string stage_row(std::vector<RenderStats> frames, int threads, std::size_t lights) {
    std::sort(frames.begin(), frames.end(),
              [](const RenderStats& x, const RenderStats& y) { return x.total_ms < y.total_ms; });
    const RenderStats& s = frames[frames.size() / 2];
    const double coverage = s.raster_ms / threads, resolve = s.resolve_ms / threads,
                 shading = s.shade_ms / threads - resolve;
    char row[256];
    std::snprintf(row, sizeof row, "| %llu | %zu | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f |\n",
                  static_cast<unsigned long long>(s.triangles_in), lights, s.vertex_ms, s.setup_ms, s.binning_ms,
                  coverage, shading, resolve,
                  s.total_ms - s.vertex_ms - s.setup_ms - s.binning_ms - coverage - shading - resolve, s.total_ms);
    return row;
}

}  // namespace shade::bench
