// A render job end to end: read the scene and config, apply overrides, plan,
// render, and write the outputs atomically. What `shade render` runs, and what
// a batch runs once per job.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/config.h"
#include "core/render.h"

namespace shade {

/// Values given on the command line; each overrides the config's.
struct Overrides {
    std::optional<int> width, height, threads, samples;
    std::optional<Precision> precision;
    std::optional<KernelChoice> kernel;
    std::optional<ShadingMode> shading;
    std::optional<SpecularModel> specular;
    std::optional<std::filesystem::path> hdr, display;
    std::optional<std::string> transform;
};

struct RenderJob {
    std::filesystem::path scene;
    std::optional<std::filesystem::path> config;  ///< none: the built-in defaults
    Overrides overrides;
};

struct JobResult {
    std::vector<std::filesystem::path> written;
    std::vector<std::string> warnings;
    nlohmann::json stats;
    RenderResult render;
};

/// The config a job renders with: the file (or defaults), then the overrides.
/// Throws InputError on a bad config or override.
Config resolve_config(const RenderJob& job);

/// Where outputs go when neither the config nor the overrides name any:
/// out/<scene stem>.exr and out/<scene stem>.png.
void default_outputs(const std::filesystem::path& scene, OutputSettings& output);

/// Runs the job. Every input is checked before the render starts, and outputs
/// appear only when all of them were written. Throws InputError / RuntimeFailure.
JobResult run_render_job(const RenderJob& job);

}  // namespace shade
