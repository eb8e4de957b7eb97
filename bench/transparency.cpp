// Transparency sort modes on intersecting transparent boxes
// (examples/scenes/glass.gltf): frame time and error against the exact
// per-sample A-buffer, measured in one run. Prints a Markdown table.
// Run: build/bin/shade_transparency [scene.gltf]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/config/config.h"
#include "core/render/plan.h"
#include "core/render/render.h"

namespace {

using namespace shade;

double rmse(const Image& a, const Image& b, double* max_error) {
    double sum = 0.0;
    *max_error = 0.0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) {
        for (int c = 0; c < 3; ++c) {
            const double d = double(a.pixels[i][c]) - double(b.pixels[i][c]);
            sum += d * d;
            *max_error = std::max(*max_error, std::abs(d));
        }
    }
    return std::sqrt(sum / (3.0 * double(a.pixels.size())));
}

}  // namespace

int main(int argc, char** argv) {
    const std::string path = argc > 1 ? argv[1] : SHADE_SOURCE_DIR "/examples/scenes/glass.gltf";
    const Scene scene = load_gltf(path);
    Config config;
    config.width = 960;
    config.height = 540;
    config.samples = 4;
    config.threads = 2;
    Light key;
    key.type = LightType::directional;
    key.direction = glm::normalize(glm::vec3(-0.5f, -1.0f, -0.6f));
    config.lights = {key};
    const int repetitions = 5;
    struct Row {
        TransparencySort sort;
        double ms = 0.0;
        Image image;
    };
    std::vector<Row> rows;
    for (TransparencySort sort :
         {TransparencySort::exact, TransparencySort::none, TransparencySort::object, TransparencySort::triangle}) {
        config.transparency_sort = sort;
        const RenderPlan plan = make_plan(scene, config);
        std::vector<double> times;
        Image image;
        for (int r = 0; r < repetitions; ++r) {
            const auto start = std::chrono::steady_clock::now();
            RenderResult result = render(scene, plan);
            times.push_back(
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
            image = std::move(result.beauty);
        }
        std::sort(times.begin(), times.end());
        rows.push_back({sort, times[times.size() / 2], std::move(image)});
    }
    std::printf("%s, %dx%d, %d samples per pixel, 2 threads, median of %d frames:\n\n", path.c_str(), config.width,
                config.height, config.samples, repetitions);
    std::printf(
        "| sort | frame time (ms) | time / exact | RMSE vs exact (linear) | max abs error "
        "|\n|---|---:|---:|---:|---:|\n");
    for (const Row& row : rows) {
        double max_error = 0.0;
        const double e = rmse(row.image, rows[0].image, &max_error);
        std::printf("| %s | %.1f | %.2f | %.5f | %.4f |\n", to_string(row.sort), row.ms, row.ms / rows[0].ms, e,
                    max_error);
    }
    return 0;
}
