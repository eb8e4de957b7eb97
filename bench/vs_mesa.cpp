// Our frame time against Mesa's llvmpipe (through the test-only OSMesa peer) on the
// same scene: 1920×1080, per-pixel Blinn-Phong (our phong mode; Mesa runs the
// lecture's GLSL), 1 and 4 lights, ~100k and ~1M triangles. Both use 2 threads
// (LP_NUM_THREADS=2 for llvmpipe). Frames alternate between the two renderers so
// machine noise falls on both alike; the table gives medians and their ratio.
//
// Run: build/bin/shade_vs_mesa [frames per renderer, default 7]
#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/meshes.h"
#include "core/metrics.h"
#include "core/plan.h"
#include "core/render.h"
#include "core/shade_simd.h"
#include "peer/mesa_peer.h"

namespace {

using namespace shade;

std::string format_ms(double ms) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f", ms);
    return text;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

constexpr const char* one_light = "lights: [{type: directional, direction: [-1, -0.5, -1]}]\n";
constexpr const char* four_lights =
    "lights:\n"
    "  - {type: directional, direction: [-1, -0.5, -1], diffuse: [0.6, 0.6, 0.6]}\n"
    "  - {type: point, position: [2, 1, 2], diffuse: [0.3, 0.4, 0.9], attenuation: {constant: 1, linear: 0.1, quadratic: 0}}\n"
    "  - {type: point, position: [-2, 0.5, 1.5], diffuse: [0.8, 0.4, 0.2], attenuation: {constant: 1, linear: 0, quadratic: 0.1}}\n"
    "  - {type: spot, position: [0, 3, 1], direction: [0, -1, -0.3], spot: {exponent: 10, cutoff: 35}}\n";

}  // namespace

int main(int argc, char** argv) {
    const int frames = argc > 1 ? std::max(1, std::atoi(argv[1])) : 7;
    // As `shade` itself does (cli/main.cpp): frame arrays stay in the heap between frames.
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    setenv("LP_NUM_THREADS", "2", 0);  // before the first context: llvmpipe reads it once
    std::printf("shade vs Mesa llvmpipe, 1920x1080, per-pixel Blinn-Phong, 2 threads each (LP_NUM_THREADS=%s), median of %d frames\n\n",
                std::getenv("LP_NUM_THREADS"), frames);
    std::printf("| triangles | lights | shade ms | llvmpipe ms | llvmpipe / shade | shade --kernel scalar ms | SIMD gain | PSNR shade vs Mesa (8-bit sRGB) |\n");
    std::printf("|---:|---:|---:|---:|---:|---:|---:|---:|\n");

    std::string stage_rows;
    Material m;
    m.ambient = glm::vec3(0.35f, 0.25f, 0.15f);
    m.diffuse = glm::vec3(0.7f, 0.5f, 0.3f);
    m.specular = glm::vec3(0.5f);
    m.shininess = 40.0f;
    const int sizes[][2] = {{224, 224}, {708, 708}};  // 99,904 and 1,001,112 triangles
    for (const auto& size : sizes) {
        const Scene scene = scene_of(make_uv_sphere(size[0], size[1], 1.0f), m);
        for (const char* lights : {one_light, four_lights}) {
            const std::string yaml = std::string("gl_compat: true\nthreads: 2\nimage: {width: 1920, height: 1080}\n"
                                                 "camera: {eye: [0, 0.3, 2.6], target: [0, 0, 0]}\n"
                                                 "shading: {mode: phong, specular: blinn, local_viewer: true}\n") + lights;
            const RenderPlan plan = make_plan(scene, parse_config(yaml, "bench.yaml"));
            RenderPlan scalar_plan = plan;
            scalar_plan.kernel = KernelChoice::scalar;
            MesaPeer mesa(scene, plan);
            mesa.draw();  // warm-up: llvmpipe compiles its shaders on the first draw
            Image ours = render(scene, plan).beauty;
            std::vector<double> ours_ms, mesa_ms, scalar_ms;
            std::vector<RenderStats> stages;
            for (int i = 0; i < frames; ++i) {
                const RenderResult r = render(scene, plan);
                ours_ms.push_back(r.stats.total_ms);
                stages.push_back(r.stats);
                mesa_ms.push_back(mesa.draw());
                scalar_ms.push_back(render(scene, scalar_plan).stats.total_ms);
                if (i == 0) ours = r.beauty;
            }
            const DisplayPipeline display{DisplaySettings{}};
            const double psnr_db = psnr(to_display(ours, display), to_display(mesa.image(), display));
            const double a = median(ours_ms), b = median(mesa_ms), c = median(scalar_ms);
            std::printf("| %zu | %zu | %.1f | %.1f | %.2f | %.1f | %.2f | %.1f dB |\n", scene.instanced_triangle_count(), plan.lights.size(), a, b,
                        b / a, c, c / a, psnr_db);
            // The stages of the median frame; raster and shade are CPU time over all threads.
            std::sort(stages.begin(), stages.end(), [](const RenderStats& x, const RenderStats& y) { return x.total_ms < y.total_ms; });
            const RenderStats& s = stages[stages.size() / 2];
            stage_rows += "| " + std::to_string(s.triangles_in) + " | " + std::to_string(plan.lights.size()) + " | " +
                          format_ms(s.vertex_ms) + " | " + format_ms(s.setup_ms) + " | " + format_ms(s.binning_ms) + " | " +
                          format_ms(s.raster_ms / plan.threads) + " | " + format_ms(s.shade_ms / plan.threads) + " | " +
                          format_ms(s.total_ms - s.vertex_ms - s.setup_ms - s.binning_ms - (s.raster_ms + s.shade_ms) / plan.threads) + " | " +
                          format_ms(s.total_ms) + " |\n";
            std::fflush(stdout);
        }
    }
    std::printf("\nllvmpipe / shade > 1: shade is faster by that factor. SIMD gain: the scalar kernel's frame time / the SIMD one's (%s).\n",
                simd_target().c_str());
    std::printf("\nshade's stages (median frame; coverage and shading are CPU time over all threads ÷ threads):\n\n"
                "| triangles | lights | vertex ms | set-up ms | binning ms | coverage ms | shade ms | other ms | frame ms |\n"
                "|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n%s"
                "\nother: the framebuffer's allocation and background, threads starting, and what the CPU-time split misses.\n",
                stage_rows.c_str());
    return 0;
}
