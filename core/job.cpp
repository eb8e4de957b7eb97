#include "core/job.h"

#include <chrono>

#include "core/error.h"
#include "core/image_io.h"
#include "core/plan.h"

namespace shade {

Config resolve_config(const RenderJob& job) {
    Config config = job.config ? load_config(*job.config) : Config{};
    const Overrides& o = job.overrides;
    if (o.width) {
        if (*o.width < 1 || *o.width > 65536) throw InputError("arguments", "--width: expected 1 to 65536, got " + std::to_string(*o.width));
        config.width = *o.width;
    }
    if (o.height) {
        if (*o.height < 1 || *o.height > 65536) throw InputError("arguments", "--height: expected 1 to 65536, got " + std::to_string(*o.height));
        config.height = *o.height;
    }
    if (o.threads) {
        if (*o.threads < 0 || *o.threads > 1024) throw InputError("arguments", "--threads: expected 0 to 1024, got " + std::to_string(*o.threads));
        config.threads = *o.threads;
    }
    if (o.samples) {
        if (!valid_sample_count(*o.samples)) {
            throw InputError("arguments", "--samples: expected a square number (1, 4, 9, 16, ..., 256), got " + std::to_string(*o.samples));
        }
        config.samples = *o.samples;
    }
    if (o.precision) config.precision = *o.precision;
    if (o.kernel) config.kernel = *o.kernel;
    if (o.shading) config.shading = *o.shading;
    if (o.specular) config.specular = *o.specular;
    if (o.hdr) config.output.hdr = *o.hdr;
    if (o.display) config.output.display = *o.display;
    if (o.transform && !config.output.transform.parse(*o.transform)) {
        throw InputError("arguments", "--transform: expected none, srgb or gamma:G with G > 0, got '" + *o.transform + "'");
    }
    return config;
}

void default_outputs(const std::filesystem::path& scene, OutputSettings& output) {
    if (output.hdr || output.display) return;
    const std::string stem = scene.stem().string();
    output.hdr = std::filesystem::path("out") / (stem + ".exr");
    output.display = std::filesystem::path("out") / (stem + ".png");
}

namespace {

void check_outputs(const OutputSettings& output) {
    if (output.hdr && output.hdr->extension() != ".exr") {
        throw InputError("arguments", output.hdr->string() + ": the HDR output must be an .exr file");
    }
    if (output.display && (output.display->extension() == ".exr" || !can_write_image(*output.display))) {
        throw InputError("arguments", output.display->string() + ": expected a display image name (.png, .jpg, .tif, ...)");
    }
    if (output.hdr && output.display && *output.hdr == *output.display) {
        throw InputError("arguments", output.hdr->string() + ": the HDR and display outputs are the same file");
    }
}

}  // namespace

JobResult run_render_job(const RenderJob& job) {
    const auto start = std::chrono::steady_clock::now();
    Config config = resolve_config(job);
    default_outputs(job.scene, config.output);
    check_outputs(config.output);

    Scene scene = load_gltf(job.scene);
    JobResult result;
    result.warnings = apply_material_overrides(config, scene);
    const RenderPlan plan = make_plan(scene, config);
    result.warnings.insert(result.warnings.end(), plan.warnings.begin(), plan.warnings.end());

    result.render = render(scene, plan);
    result.stats = stats_json(plan, result.render.stats);
    result.stats["scene"] = job.scene.string();
    result.stats["config"] = job.config ? job.config->string() : "built-in defaults";

    std::map<std::string, std::string> metadata = {
        {"shade:version", SHADE_VERSION},
        {"shade:scene", job.scene.string()},
        {"shade:config", config.source.empty() ? "built-in defaults" : config.source.string()},
        {"shade:shading", to_string(plan.shading)},
        {"shade:specular", to_string(plan.params.specular)},
        {"shade:features", features_json(plan.features).dump()},
    };
    // Both files are written under temporary names first; neither appears unless both succeed.
    std::vector<PendingFile> pending;
    if (config.output.hdr) pending.push_back(write_exr(*config.output.hdr, result.render.beauty, metadata));
    if (config.output.display) {
        pending.push_back(write_display(*config.output.display, result.render.beauty, config.output.transform));
    }
    for (PendingFile& f : pending) {
        f.commit();
        result.written.push_back(f.target());
    }
    nlohmann::json outputs = nlohmann::json::array();
    for (const auto& p : result.written) outputs.push_back(p.string());
    result.stats["outputs"] = outputs;
    result.stats["time_ms"]["job"] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return result;
}

}  // namespace shade
