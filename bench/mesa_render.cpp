// llvmpipe's whole process for scripts/bench/process_bench.sh: what `shade render
// SCENE -c CONFIG -o OUT.exr` does, with the frame drawn by Mesa's llvmpipe through the
// test-only OSMesa peer instead of shade's renderer. Loading, the plan and the EXR
// writer are shade's (the same files read and the same bytes written), so the two
// processes differ in the renderer alone: its start-up (Mesa's libraries, llvmpipe's
// shader compilation), its frame and its read-back.
// Usage: shade_mesa_render SCENE.gltf CONFIG.yaml OUT.exr   (LP_NUM_THREADS as the config's threads)
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "core/config/config.h"
#include "core/output/image_io.h"
#include "core/output/output_files.h"
#include "core/render/plan.h"
#include "core/scene/scene.h"
#include "peer/mesa_peer.h"

int main(int argc, char** argv) {
    if (argc != 4) {
        std::fprintf(stderr, "usage: shade_mesa_render SCENE.gltf CONFIG.yaml OUT.exr\n");
        return 2;
    }
    try {
        const shade::Scene scene = shade::load_gltf(argv[1]);
        const shade::Config config = shade::load_config(std::filesystem::path(argv[2]));
        const shade::RenderPlan plan = shade::make_plan(scene, config);
        const std::string threads = std::to_string(plan.threads);
        setenv("LP_NUM_THREADS", threads.c_str(), 0);  // before the context: llvmpipe reads it once
        shade::MesaPeer mesa(scene, plan);
        mesa.draw();
        shade::commit(shade::write_exr(argv[3], mesa.image(), {}, {}, {}));
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "shade_mesa_render: %s\n", e.what());
        return 1;
    }
}
