// Frame time at 1920×1080 on a ~100k-triangle mesh: 1 and 2 threads and the
// speed-up; the kernel specialised for a diffuse-only scene against the generic
// kernel; then the stages of issue 15's four frames (bench/frames.h, the frames of
// shade_vs_mesa) and the 1 M-triangle, 4-light frame's speed-up from 1 to 2 threads,
// frames alternating between the two. Run: build/bin/shade_bench (add
// --benchmark_repetitions=N); build/bin/shade_bench --first-frames prints only the first
// frames of a process; build/bin/shade_bench --textured MODEL a textured model's shading
// against its maps dropped; build/bin/shade_bench --samples the frames at 4 spp against 1;
// build/bin/shade_bench --frame SEGMENTS LIGHTS N [MODE [SAMPLES]] renders one of the
// table's frames N times (MODE phong, gouraud or flat, default phong; SAMPLES a pixel,
// default 1) and prints its stages (for a profiler: nothing else runs).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <numbers>

#include <malloc.h>

#include <benchmark/benchmark.h>

#include "bench/frames.h"

#include "core/jobs/environment_map.h"
#include "core/render/plan.h"
#include "core/render/render.h"
#include "core/scene/meshes.h"
#include "core/scene/scene.h"

namespace {

using namespace shade;

Scene sphere_scene(int segments, int rings, const Material& material) {
    return scene_of(make_uv_sphere(segments, rings, 1.0f), material);
}

Material shiny() {
    Material m;
    m.diffuse = glm::vec3(0.7f, 0.5f, 0.3f);
    m.specular = glm::vec3(0.5f);
    m.shininess = 40.0f;
    return m;
}

Config full_hd(bool specular) {
    Config c;
    c.width = 1920;
    c.height = 1080;
    c.camera.eye = glm::vec3(0.0f, 0.3f, 2.6f);
    c.camera.target = glm::vec3(0.0f);
    Light sun;
    sun.type = LightType::directional;
    sun.direction = glm::normalize(glm::vec3(-1.0f, -0.5f, -1.0f));
    sun.specular = glm::vec3(specular ? 1.0f : 0.0f);
    Light bulb;
    bulb.type = LightType::point;
    bulb.position = glm::vec3(2.0f, 1.0f, 2.0f);
    bulb.diffuse = glm::vec3(0.3f, 0.4f, 0.9f);
    bulb.specular = glm::vec3(specular ? 0.6f : 0.0f);
    bulb.linear = 0.1f;
    c.lights = {sun, bulb};
    return c;
}

const Scene& mesh_100k() {
    static const Scene scene = sphere_scene(224, 224, shiny());  // 99,904 triangles
    return scene;
}

void BM_FrameBlinnPhong(benchmark::State& state) {
    Config config = full_hd(true);
    config.threads = int(state.range(0));
    const RenderPlan plan = make_plan(mesh_100k(), config);
    std::string kernel;
    for (auto _ : state) {
        RenderResult r = render(mesh_100k(), plan);
        kernel = r.stats.kernel;
        benchmark::DoNotOptimize(r.beauty.pixels.data());
    }
    state.SetLabel(kernel + ", " + std::to_string(mesh_100k().instanced_triangle_count()) + " triangles");
}
BENCHMARK(BM_FrameBlinnPhong)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinWarmUpTime(0.5)
    ->MinTime(2.0);

void BM_DiffuseOnly(benchmark::State& state) {
    static const Scene scene = [] {
        Material m = shiny();
        m.specular = glm::vec3(0.0f);
        return sphere_scene(224, 224, m);
    }();
    Config config = full_hd(false);
    config.threads = 1;
    config.kernel = state.range(0) ? KernelChoice::generic : KernelChoice::automatic;
    const RenderPlan plan = make_plan(scene, config);
    std::string kernel;
    for (auto _ : state) {
        RenderResult r = render(scene, plan);
        kernel = r.stats.kernel;
        benchmark::DoNotOptimize(r.beauty.pixels.data());
    }
    state.SetLabel(kernel);
}
BENCHMARK(BM_DiffuseOnly)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("generic")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinWarmUpTime(0.5)
    ->MinTime(2.0);

/// Prints the usual table, keeping each run's time for the ratios at the end.
class RatioReporter : public benchmark::ConsoleReporter {
public:
    void ReportRuns(const std::vector<Run>& runs) override {
        for (const Run& run : runs) {
            if (run.run_type == Run::RT_Iteration || run.aggregate_name == "median") {
                times_[run.run_name.function_name + "/" + run.run_name.args] = run.GetAdjustedRealTime();
            }
        }
        ConsoleReporter::ReportRuns(runs);
    }
    double time(const std::string& name) const {
        auto it = times_.find(name);
        return it == times_.end() ? 0.0 : it->second;
    }

private:
    std::map<std::string, double> times_;
};

}  // namespace

/// shade_vs_mesa's 1-light frames rendered 8 times each in a fresh process: what the
/// first frames pay for memory touched the first time (docs/performance.md).
int first_frames() {
    mallopt(M_MMAP_THRESHOLD, 1 << 30);  // as `shade` does (cli/main.cpp)
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    for (const int segments : bench::sphere_segments) {
        const Scene scene = bench::sphere(segments);
        const RenderPlan plan = bench::plan_for(scene, bench::one_light);
        std::printf("%zu triangles, frames 1-8 of one process (ms):", scene.instanced_triangle_count());
        for (int i = 0; i < 8; ++i) std::printf(" %.1f", render(scene, plan).stats.total_ms);
        std::printf("\n");
    }
    return 0;
}

/// A textured model's frame against the same model with every map dropped (its factors
/// alone), 1920×1080, 2 threads, frames alternating: the shading CPU time per visible
/// sample of each and their ratio (issue 31: the textured SIMD kernel within 4× of the
/// untextured one on DamagedHelmet).
int textured(const std::filesystem::path& model, int frames) {
    mallopt(M_MMAP_THRESHOLD, 1 << 30);  // as `shade` does (cli/main.cpp): no page is zeroed twice
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    LoadOptions options;
    options.threads = 2;
    Scene mapped = load_gltf(model, options);
    Scene plain = mapped;
    for (Material& m : plain.materials) {
        m.base_color_texture = -1;
        if (!m.gltf) continue;
        for (TextureSlot& slot : m.gltf->maps) slot.texture = -1;
        // A highlight to light, as the maps give one: the same lighting terms in both.
        m.gltf->roughness = std::min(m.gltf->roughness, 0.5f);
        static_cast<ClassicMaterial&>(m) = classic_from_gltf(*m.gltf, MapTexels{});
    }
    Config config;
    config.width = 1920, config.height = 1080, config.threads = 2;
    const RenderPlan mapped_plan = make_plan(mapped, config), plain_plan = make_plan(plain, config);
    render(mapped, mapped_plan), render(plain, plain_plan);  // first touch
    std::vector<double> a, b;
    std::string kernels[2];
    for (int i = 0; i < frames; ++i) {
        for (int k = 0; k < 2; ++k) {
            const RenderResult r = k == 0 ? render(mapped, mapped_plan) : render(plain, plain_plan);
            (k == 0 ? a : b)
                .push_back(1e6 * r.stats.shade_ms / double(std::max<std::uint64_t>(1, r.stats.samples_shaded)));
            kernels[k] = r.stats.kernel;
        }
    }
    std::printf(
        "%s 1920x1080, 2 threads, shading CPU per visible sample (medians of %d alternating frames):\n"
        "  with its maps (%s)  %8.1f ns\n  maps dropped (%s)  %8.1f ns\n  ratio  %.2f\n",
        model.filename().string().c_str(), frames, kernels[0].c_str(), bench::median(a), kernels[1].c_str(),
        bench::median(b), bench::median(a) / bench::median(b));
    return 0;
}

/// shade_vs_mesa's frames at 1 and 4 samples per pixel, frames alternating: the 4 spp
/// frame's time over the 1 spp frame's (issue 31: at most 3).
int samples_per_pixel(int frames) {
    mallopt(M_MMAP_THRESHOLD, 1 << 30);  // as `shade` does (cli/main.cpp)
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    std::printf("| triangles | lights | 1 spp | 4 spp | 4 spp / 1 spp |\n|---:|---:|---:|---:|---:|\n");
    for (const int segments : bench::sphere_segments) {
        const Scene scene = bench::sphere(segments);
        for (const char* lights : {bench::one_light, bench::four_lights}) {
            const RenderPlan one = bench::plan_for(scene, lights);
            RenderPlan four = one;
            four.samples = 4;
            render(scene, one), render(scene, four);  // first touch
            std::vector<double> a, b;
            for (int i = 0; i < frames; ++i) {
                a.push_back(render(scene, one).stats.total_ms);
                b.push_back(render(scene, four).stats.total_ms);
            }
            std::printf("| %zu | %zu | %.1f ms | %.1f ms | %.2f |\n", scene.instanced_triangle_count(),
                        one.lights_f.directional.size() + one.lights_f.point.size() + one.lights_f.spot.size(),
                        bench::median(a), bench::median(b), bench::median(b) / bench::median(a));
        }
    }
    return 0;
}

/// One of the table's frames (bench::sphere_segments, 1 or 4 lights), rendered alone.
int one_frame(int segments, int light_count, int frames, const char* mode, int samples) {
    mallopt(M_MMAP_THRESHOLD, 1 << 30);  // as `shade` does (cli/main.cpp)
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    const Scene scene = bench::sphere(segments);
    RenderPlan plan = bench::plan_for(scene, light_count == 4 ? bench::four_lights : bench::one_light, 2, mode);
    plan.samples = samples;
    std::vector<RenderStats> stats;
    for (int i = 0; i < frames; ++i) stats.push_back(render(scene, plan).stats);
    std::printf("%s%s", bench::stage_header, bench::stage_row(stats, plan.threads, std::size_t(light_count)).c_str());
    return 0;
}

int main(int argc, char** argv) {
    if (argc >= 5 && argc <= 7 && std::string(argv[1]) == "--frame")
        return one_frame(std::atoi(argv[2]), std::atoi(argv[3]), std::max(1, std::atoi(argv[4])),
                         argc >= 6 ? argv[5] : "phong", argc == 7 ? std::max(1, std::atoi(argv[6])) : 1);
    if (argc == 2 && std::string(argv[1]) == "--first-frames") return first_frames();
    if (argc == 3 && std::string(argv[1]) == "--textured") return textured(argv[2], 15);
    if (argc == 2 && std::string(argv[1]) == "--samples") return samples_per_pixel(7);
    benchmark::Initialize(&argc, argv);
    RatioReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    const double t1 = reporter.time("BM_FrameBlinnPhong/threads:1"), t2 = reporter.time("BM_FrameBlinnPhong/threads:2");
    const double fast = reporter.time("BM_DiffuseOnly/generic:0"), generic = reporter.time("BM_DiffuseOnly/generic:1");
    std::printf("\n1920x1080, %zu triangles, per-pixel Blinn-Phong, 2 lights:\n",
                mesh_100k().instanced_triangle_count());
    std::printf("  frame time 1 thread   %8.1f ms\n  frame time 2 threads  %8.1f ms\n  thread speed-up       %8.2fx\n",
                t1, t2, t2 > 0 ? t1 / t2 : 0.0);
    std::printf("diffuse-only scene, 1 thread:\n  specialised / generic frame time  %.3f (generic is %.2fx slower)\n",
                generic > 0 ? fast / generic : 0.0, fast > 0 ? generic / fast : 0.0);

    // As `shade` itself does (cli/main.cpp): frame arrays stay in the heap between frames.
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    constexpr int frames = 7;
    std::string rows;
    double one_thread = 0.0, two_threads = 0.0;
    for (const int segments : bench::sphere_segments) {
        const Scene scene = bench::sphere(segments);
        for (const char* lights : {bench::one_light, bench::four_lights}) {
            const RenderPlan plan = bench::plan_for(scene, lights), single = bench::plan_for(scene, lights, 1);
            const bool scaling = segments == bench::sphere_segments[1] && lights == bench::four_lights;
            render(scene, plan);  // warm-up: the first frame touches its memory for the first time
            std::vector<RenderStats> stages;
            std::vector<double> ms1, ms2;
            for (int i = 0; i < frames; ++i) {
                stages.push_back(render(scene, plan).stats);
                ms2.push_back(stages.back().total_ms);
                if (scaling) ms1.push_back(render(scene, single).stats.total_ms);
            }
            rows += bench::stage_row(stages, plan.threads, plan.lights.size());
            if (scaling) one_thread = bench::median(ms1), two_threads = bench::median(ms2);
        }
    }
    std::printf(
        "\nissue 15's frames (1920x1080, per-pixel Blinn-Phong, 2 threads), stages of the median of %d frames "
        "(coverage, shading and resolve: CPU time over both threads / 2):\n\n%s%s",
        frames, bench::stage_header, rows.c_str());
    std::printf(
        "\n1,001,112 triangles, 4 lights: 1 thread %.1f ms, 2 threads %.1f ms, speed-up %.2fx (medians of %d "
        "alternating frames)\n",
        one_thread, two_threads, two_threads > 0 ? one_thread / two_threads : 0.0, frames);

    // The asset's model against the lecture's: glTF's BRDF with an environment map
    // against classic Blinn-Phong, the 100k sphere at 1920x1080, 2 threads.
    {
        Config classic = full_hd(true);
        classic.threads = 2;
        Config gltf = classic;
        gltf.brdf = Brdf::gltf;
        gltf.environment.map = std::filesystem::path(SHADE_EXAMPLES_DIR) / "environments" / "studio.exr";
        const auto start = std::chrono::steady_clock::now();
        const LoadedEnvironment env = load_environment(gltf.environment);
        const double prepare_ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
        const RenderPlan classic_plan = make_plan(mesh_100k(), classic);
        RenderPlan gltf_plan = make_plan(mesh_100k(), gltf);
        gltf_plan.environment = env.environment;
        render(mesh_100k(), classic_plan);
        render(mesh_100k(), gltf_plan);
        std::vector<double> a, b;
        std::string kernels;
        for (int i = 0; i < frames; ++i) {
            a.push_back(render(mesh_100k(), classic_plan).stats.total_ms);
            const RenderResult r = render(mesh_100k(), gltf_plan);
            b.push_back(r.stats.total_ms);
            kernels = r.stats.kernel;
        }
        std::printf(
            "\n1920x1080, %zu triangles, 2 threads: classic Blinn-Phong %.1f ms, glTF BRDF with an environment %.1f "
            "ms (%s), ratio %.2f (medians of %d alternating frames); the environment's preparation %.1f ms\n",
            mesh_100k().instanced_triangle_count(), bench::median(a), bench::median(b), kernels.c_str(),
            bench::median(b) / bench::median(a), frames, prepare_ms);
    }
    benchmark::Shutdown();
    return 0;
}
