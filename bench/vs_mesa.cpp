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

#include "bench/frames.h"
#include "core/output/metrics.h"
#include "core/render/shading_simd.h"
#include "peer/mesa_peer.h"

using namespace shade;
using namespace shade::bench;

int main(int argc, char** argv) {
    const int frames = argc > 1 ? std::max(1, std::atoi(argv[1])) : 7;
    // As `shade` itself does (cli/main.cpp): frame arrays stay in the heap between frames.
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    setenv("LP_NUM_THREADS", "2", 0);  // before the first context: llvmpipe reads it once
    std::printf(
        "shade vs Mesa llvmpipe, 1920x1080, per-pixel Blinn-Phong, 2 threads each (LP_NUM_THREADS=%s), median of %d "
        "frames\n\n",
        std::getenv("LP_NUM_THREADS"), frames);
    std::printf(
        "| triangles | lights | shade ms | llvmpipe ms | llvmpipe / shade | shade --kernel scalar ms | SIMD gain | "
        "PSNR shade vs Mesa (8-bit sRGB) |\n");
    std::printf("|---:|---:|---:|---:|---:|---:|---:|---:|\n");

    std::string stage_rows;
    for (const int segments : sphere_segments) {
        const Scene scene = sphere(segments);
        for (const char* lights : {one_light, four_lights}) {
            const RenderPlan plan = plan_for(scene, lights);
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
            std::printf("| %zu | %zu | %.1f | %.1f | %.2f | %.1f | %.2f | %.1f dB |\n",
                        scene.instanced_triangle_count(), plan.lights.size(), a, b, b / a, c, c / a, psnr_db);
            stage_rows += stage_row(stages, plan.threads, plan.lights.size());
            std::fflush(stdout);
        }
    }
    std::printf(
        "\nllvmpipe / shade > 1: shade is faster by that factor. SIMD gain: the scalar kernel's frame time / the SIMD "
        "one's (%s).\n",
        simd_target().c_str());

    // The per-vertex modes (Mesa: fixed-function GL lighting, glShadeModel) against the
    // same frame shaded per pixel, all in one alternation so the ratios share the noise.
    std::printf(
        "\nGouraud and flat (GL's provoking vertex), median of %d frames, beside the per-pixel frame:\n\n"
        "| triangles | lights | Phong ms | Gouraud ms | flat ms | Gouraud / Phong | flat / Phong | llvmpipe "
        "Gouraud ms | llvmpipe / shade Gouraud | PSNR Gouraud vs Mesa |\n"
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        frames);
    for (const int segments : sphere_segments) {
        const Scene scene = sphere(segments);
        for (const char* lights : {one_light, four_lights}) {
            const RenderPlan phong = plan_for(scene, lights), gouraud = plan_for(scene, lights, 2, "gouraud"),
                             flat = plan_for(scene, lights, 2, "flat");
            MesaPeer mesa(scene, gouraud);
            mesa.draw();
            std::vector<double> phong_ms, gouraud_ms, flat_ms, mesa_ms;
            Image ours;
            for (int i = 0; i < frames; ++i) {
                phong_ms.push_back(render(scene, phong).stats.total_ms);
                const RenderResult g = render(scene, gouraud);
                gouraud_ms.push_back(g.stats.total_ms);
                if (i == 0) ours = g.beauty;
                flat_ms.push_back(render(scene, flat).stats.total_ms);
                mesa_ms.push_back(mesa.draw());
            }
            const DisplayPipeline display{DisplaySettings{}};
            const double psnr_db = psnr(to_display(ours, display), to_display(mesa.image(), display));
            const double p = median(phong_ms), g = median(gouraud_ms), f = median(flat_ms), m = median(mesa_ms);
            std::printf("| %zu | %zu | %.1f | %.1f | %.1f | %.2f | %.2f | %.1f | %.2f | %.1f dB |\n",
                        scene.instanced_triangle_count(), phong.lights.size(), p, g, f, g / p, f / p, m, m / g,
                        psnr_db);
            std::fflush(stdout);
        }
    }
    std::printf(
        "\nshade's stages (median frame; coverage, shading and resolve are CPU time over all threads ÷ "
        "threads):\n\n%s%s"
        "\nother: threads starting, the frame's arrays, and what the CPU-time split misses.\n",
        stage_header, stage_rows.c_str());
    return 0;
}
