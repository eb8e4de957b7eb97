// The shade command line: parses arguments, calls core/, prints, and owns the
// exit codes (0 success, 2 bad input or usage, 1 any other failure).
#include <malloc.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <optional>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli/progress.h"
#include "cli/signals.h"
#include "core/config/choices.h"
#include "core/jobs/batch.h"
#include "core/jobs/compare.h"
#include "core/jobs/job.h"
#include "core/jobs/sequence.h"
#include "core/jobs/trade.h"
#include "core/scene/scene.h"
#include "core/util/error.h"

namespace {

constexpr int exit_ok = 0;
constexpr int exit_failure = 1;
constexpr int exit_bad_input = 2;

void print_error(const std::string& stage, const std::string& message) {
    std::cerr << "shade: error: " << stage << ": " << shade::one_line(message) << "\n";
}

void print_info_text(const nlohmann::json& info) {
    std::cout << info["file"].get<std::string>() << "\n";
    std::cout << "  scene " << info["scene"] << " of " << info["scenes"] << ", " << info["nodes"].size() << " nodes, "
              << info["instances"] << " mesh instances\n";
    std::cout << "  " << info["triangles"] << " triangles, " << info["vertices"] << " vertices (instanced)\n";
    std::cout << "  meshes (" << info["meshes"].size() << "):\n";
    for (const auto& m : info["meshes"]) {
        std::cout << "    " << m["name"].get<std::string>() << ": " << m["primitives"].size() << " primitives, "
                  << m["triangles"] << " triangles, " << m["vertices"] << " vertices\n";
    }
    std::cout << "  materials (" << info["materials"].size() << "):";
    for (const auto& m : info["materials"]) std::cout << " '" << m["name"].get<std::string>() << "'";
    std::cout << "\n  textures (" << info["textures"].size() << "):";
    for (const auto& t : info["textures"])
        std::cout << " " << t["name"].get<std::string>() << " " << t["width"] << "x" << t["height"];
    std::cout << "\n  cameras (" << info["cameras"].size() << "):";
    for (const auto& c : info["cameras"])
        std::cout << " '" << c["name"].get<std::string>() << "' " << c["type"].get<std::string>();
    std::cout << "\n  lights (" << info["lights"].size() << "):";
    for (const auto& l : info["lights"])
        std::cout << " '" << l["name"].get<std::string>() << "' " << l["type"].get<std::string>();
    std::cout << "\n";
    if (info["world_bounds"].is_null()) {
        std::cout << "  world bounds: empty\n";
    } else {
        std::cout << "  world bounds: min " << info["world_bounds"]["min"].dump() << " max "
                  << info["world_bounds"]["max"].dump() << "\n";
    }
}

/// "a (what a does), b (what b does) or c (...)": a setting's table as help text.
template <typename Table>
std::string described(const Table& table) {
    std::string out;
    std::size_t i = 0;
    for (const auto& c : table) {
        out += i == 0 ? "" : i + 1 == std::size(table) ? " or " : ", ";
        out += std::string(c.name) + " (" + std::string(c.meaning) + ")";
        ++i;
    }
    return out;
}

/// The display and EXR options shared by render, convert and chart, as given.
struct OutputFlags {
    std::string hdr, display, transform, tonemap, compression, png_compression, ocio_config, ocio_source;
    std::vector<std::string> aovs;
    float exposure = 0.0f;
    int bits = 8;
    bool half = false, dither = false, no_dither = false;
};

void add_display_flags(CLI::App* cmd, OutputFlags& f) {
    cmd->add_option("--transform", f.transform,
                    "Display transform: srgb (default), none, gamma:G, gamma:A,E,G (the display model I = A(V+E)^G), "
                    "ocio:DISPLAY/VIEW or ocio:COLORSPACE");
    cmd->add_option("--exposure", f.exposure, "Exposure in stops, applied to linear light before the transform");
    cmd->add_option("--tonemap", f.tonemap, shade::names_of<shade::ToneMap>() + " (default none)")
        ->check(CLI::IsMember(shade::names(shade::tone_maps)));
    cmd->add_option("--bits", f.bits, "Display image bits per channel: 8 (default) or 16")
        ->check(CLI::IsMember({8, 16}));
    cmd->add_flag("--dither", f.dither, "Dither before quantising (default for 8 bits)");
    cmd->add_flag("--no-dither", f.no_dither, "Do not dither (default for 16 bits)");
    cmd->add_option(
        "--png-compression", f.png_compression,
        "PNG: fast (default: run-length zlib, ~10x faster on dithered images) or a zlib level 1-9 (smaller, slower)");
    cmd->add_option("--ocio-config", f.ocio_config,
                    "OpenColorIO config for ocio: transforms (default $OCIO, else configs/ocio/config.ocio)");
    cmd->add_option("--ocio-source", f.ocio_source,
                    "Colour space of the linear pixels in the OCIO config (default scene_linear)");
}

void add_exr_flags(CLI::App* cmd, OutputFlags& f) {
    cmd->add_flag("--half", f.half, "Write the EXR as half floats (values beyond 65504 are clamped, with a warning)");
    cmd->add_option("--compression", f.compression,
                    "EXR compression: " + shade::name_list(shade::exr_compressions) + " (default zip)");
}

/// A number as a setting's text, exactly (the decoder reads it back).
std::string number_text(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", v);
    return text;
}

/// Each flag given, as the config setting it stands for, with the flag as its origin:
/// the config's own decoder reads them, so a bad value is reported as the file's would
/// be, naming the flag. Only the CLI knows the flags' spellings.
void add_setting(std::vector<shade::Setting>& out, const CLI::App* cmd, const char* flag, const char* key,
                 const std::string& value) {
    // Not every subcommand has every flag (compare has no --compression).
    if (const CLI::Option* option = cmd->get_option_no_throw(flag); option && option->count() > 0)
        out.push_back({key, value, flag});
}

/// `render --orbit`: every frame from one loaded scene, the bar counting frames.
int run_orbit_command(const shade::RenderJob& job, const shade::Orbit& orbit, bool resume, bool quiet) {
    shade_cli::Progress progress(shade_cli::Progress::choose(quiet), std::size_t(orbit.frames));
    std::size_t rendered = 0, skipped = 0;
    std::set<std::string> warned;
    shade::SequenceObserver observer;
    observer.started = [&](int frame, shade::RenderProgress* tiles) {
        // The counter lives for the frame's render; the bar holds it no longer.
        progress.started("frame " + std::to_string(frame), std::shared_ptr<shade::RenderProgress>(tiles, [](auto*) {}));
    };
    observer.finished = [&](int frame, const shade::JobResult& r, bool was_skipped) {
        (was_skipped ? skipped : rendered) += 1;
        std::string line = "frame " + std::to_string(frame) + (was_skipped ? ": up to date" : ":");
        for (const auto& p : r.written) line += " " + p.string();
        progress.finished(line);
        progress.started("", nullptr);
        for (const std::string& w : r.warnings) {
            if (!quiet && warned.insert(w).second) std::cerr << "shade: warning: " << w << "\n";  // once, not per frame
        }
    };
    shade::run_orbit(job, orbit, resume, observer);
    progress.stop();
    if (!quiet) std::cerr << "shade: " << rendered << " frames rendered, " << skipped << " up to date\n";
    return exit_ok;
}

/// `--set KEY=VALUE` entries as settings, after the other flags (so they win), in the
/// order given; a short name or a key of the config file (checked now).
void add_set_entries(std::vector<shade::Setting>& out, const std::vector<std::string>& entries) {
    for (const std::string& entry : entries) {
        const auto eq = entry.find('=');
        if (eq == std::string::npos || eq == 0)
            throw shade::InputError("arguments", "--set " + entry + ": expected KEY=VALUE (e.g. image.width=640)");
        out.push_back(shade::variant_setting(entry.substr(0, eq), entry.substr(eq + 1), "--set"));
    }
}

const char* const set_help =
    "KEY=VALUE: a setting of the config file by its key (image.width=640, fog.mode=linear, "
    "camera.eye=[0,1,4], lights=[{type: point, position: [0,2,0]}]) or a short name (shading=flat); "
    "repeatable, applied after the other flags";

std::vector<shade::Setting> output_settings_from(const CLI::App* cmd, const OutputFlags& f) {
    std::vector<shade::Setting> s;
    // -o is the output folder of `compare`: the paths count only where they were read.
    if (!f.hdr.empty()) s.push_back({"output.hdr", f.hdr, "-o"});
    if (!f.display.empty()) s.push_back({"output.display", f.display, "--display"});
    add_setting(s, cmd, "--transform", "output.transform", f.transform);
    add_setting(s, cmd, "--tonemap", "output.tonemap", f.tonemap);
    add_setting(s, cmd, "--compression", "output.compression", f.compression);
    add_setting(s, cmd, "--png-compression", "output.png_compression", f.png_compression);
    add_setting(s, cmd, "--ocio-config", "output.ocio_config", f.ocio_config);
    add_setting(s, cmd, "--ocio-source", "output.ocio_source", f.ocio_source);
    add_setting(s, cmd, "--exposure", "output.exposure", number_text(f.exposure));
    add_setting(s, cmd, "--bits", "output.bits", std::to_string(f.bits));
    if (f.half) s.push_back({"output.half", "true", "--half"});
    if (f.dither && f.no_dither) throw shade::InputError("arguments", "--dither and --no-dither contradict each other");
    if (f.dither) s.push_back({"output.dither", "true", "--dither"});
    if (f.no_dither) s.push_back({"output.dither", "false", "--no-dither"});
    if (!f.aovs.empty()) {
        std::string list;
        for (const std::string& a : f.aovs) list += (list.empty() ? "" : ",") + a;
        s.push_back({"output.aovs", list, "--aov"});
    }
    return s;
}

/// `shade batch`: the log on stdout (or --log), progress on stderr; exit 0 when no job
/// failed, 1 when any did, 2 when the batch file or the arguments are bad.
int run_batch_command(const std::string& file, const std::string& shard_text, const std::string& log_path, int threads,
                      int jobs, bool resume, bool quiet, bool list) {
    const shade::BatchFile batch = shade::load_batch(file);
    shade::BatchOptions options;
    options.shard = shade::parse_shard(shard_text, "--shard");
    options.resume = resume;
    options.threads = threads;
    options.parallel_jobs = jobs;
    if (threads < 0 || jobs < 0) throw shade::InputError("arguments", "--threads and --jobs must be 0 or more");
    const std::vector<std::size_t> mine = shade::shard_jobs(batch.jobs.size(), options.shard);
    if (list) {
        for (std::size_t i : mine) {
            const shade::BatchJobSpec& j = batch.jobs[i];
            std::cout << i << "\t" << j.name << "\t" << j.scene.string() << "\t"
                      << (j.config ? j.config->string() : "-") << "\n";
        }
        return exit_ok;
    }
    // The log is written as it goes, a whole line per job, so a killed batch leaves
    // the lines of the jobs it finished; stdout when no --log is given.
    std::optional<shade::LineFile> log;
    if (!log_path.empty()) log.emplace(log_path);
    std::string log_failure;
    shade_cli::Progress progress(shade_cli::Progress::choose(quiet), mine.size());
    shade::BatchObserver observer;
    observer.started = [&](const shade::BatchJobSpec& j, std::shared_ptr<shade::RenderProgress> tiles) {
        progress.started(j.name, std::move(tiles));
    };
    observer.finished = [&](const shade::JobRecord& r) {
        const std::string line = r.to_json().dump();
        if (log) {
            if (auto failure = log->append(line); failure && log_failure.empty()) log_failure = *failure;
        } else {
            std::fprintf(stdout, "%s\n", line.c_str());
            std::fflush(stdout);
        }
        char text[512];
        std::snprintf(text, sizeof text, "%s %s (%.2f s)%s%s", r.name.c_str(), r.status.c_str(), r.time_ms / 1000.0,
                      r.error.empty() ? "" : ": ", shade::one_line(r.error).c_str());
        progress.finished(text);
    };
    const shade::BatchSummary summary = shade::run_batch(batch, options, observer);
    progress.stop();
    if (log) {
        if (auto failure = log->close(); failure && log_failure.empty()) log_failure = *failure;
    }
    if (!quiet) {
        std::fprintf(stderr, "shade: batch: %zu done, %zu up to date, %zu failed (shard %d/%d, %zu of %zu jobs)\n",
                     summary.done, summary.skipped, summary.failed, options.shard.index, options.shard.count,
                     mine.size(), batch.jobs.size());
    }
    if (!log_failure.empty()) {
        print_error("output",
                    log_failure + " (the log holds whole lines only; the jobs' outputs are as reported above)");
        return exit_failure;
    }
    return summary.failed > 0 ? exit_failure : exit_ok;
}

}  // namespace

/// The CPU time the process spent before main: the dynamic loader mapping and
/// relocating the libraries, and their static constructors (one thread, CPU-bound).
double startup_cpu_ms() {
    timespec cpu{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu);
    return double(cpu.tv_sec) * 1e3 + double(cpu.tv_nsec) * 1e-6;
}

/// --stats json's time items from the process's start: the job's stages (core/jobs/job.cpp)
/// are preceded by start-up and argument parsing, and `job` becomes the whole process.
void add_process_times(nlohmann::json& stats, double startup_ms, std::chrono::steady_clock::time_point main_entered,
                       std::chrono::steady_clock::time_point job_started) {
    using ms = std::chrono::duration<double, std::milli>;
    nlohmann::json& t = stats["time_ms"];
    t["startup"] = startup_ms;
    t["arguments"] = ms(job_started - main_entered).count();
    t["job"] = startup_ms + ms(std::chrono::steady_clock::now() - main_entered).count();
}

int main(int argc, char** argv) {
    const double startup_ms = startup_cpu_ms();
    const auto main_entered = std::chrono::steady_clock::now();
    shade_cli::end_cleanly_on_signals();
    // A frame allocates its vertex, triangle and tile arrays afresh (tens of MB for a
    // million triangles). glibc would map each from the kernel and unmap it on free, so
    // every frame of a batch paid first-touch page faults again; kept in the heap, the
    // next frame reuses pages already mapped (as llvmpipe keeps its scene buffers).
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    CLI::App app{
        "shade: offline shading of glTF 2.0 scenes with the classic lighting model\n"
        "(ambient, diffuse, specular, emission; Phong and Blinn-Phong; flat, Gouraud and Phong shading),\n"
        "in linear float, to HDR OpenEXR and a display image."};
    app.set_version_flag("--version", SHADE_VERSION);
    app.require_subcommand(1);

    // shade render
    shade::RenderJob job;
    std::string config_path, shading, specular, stats_format, precision, kernel, sort, blend;
    std::vector<std::string> render_set;
    std::string camera, eye, target, up, orbit;
    double fov = 0.0;
    int width = 0, height = 0, threads = 0, samples = 1;
    double memory_limit = 0.0;
    bool quiet = false, print_config = false, render_resume = false;
    OutputFlags render_out;
    CLI::App* render = app.add_subcommand("render", "Render a scene to an EXR and a display image");
    render->add_option("scene", job.scene, "glTF 2.0 scene (.gltf or .glb)")->required();
    render->add_option("-c,--config", config_path,
                       "Lighting config (.yaml, .yml or .json); built-in defaults when absent");
    render->add_option("-o,--output", render_out.hdr,
                       "HDR output (.exr); default out/<scene>.exr when no output is named");
    render->add_option("--display", render_out.display,
                       "Display output (.png, .jpg, .tif); default out/<scene>.png when no output is named");
    add_display_flags(render, render_out);
    add_exr_flags(render, render_out);
    render
        ->add_option("--aov", render_out.aovs, "EXR layers besides beauty: " + shade::name_list(shade::aov_names, ","))
        ->delimiter(',');
    render->add_option("--width", width, "Image width in pixels (overrides image.width)");
    render->add_option("--height", height, "Image height in pixels (overrides image.height)");
    render->add_option("--samples", samples, "Samples per pixel: 1, 4, 9, 16, ... 256 (overrides image.samples)");
    // Choices and help from the settings' tables (core/config/choices.h).
    render->add_option("--shading", shading, shade::names_of<shade::ShadingMode>() + " (overrides shading.mode)");
    render->add_option("--specular", specular,
                       shade::names_of<shade::SpecularModel>() + " (overrides shading.specular)");
    render
        ->add_option("--precision", precision,
                     shade::names_of<shade::Precision>() + ": the scalar the lighting is evaluated in")
        ->check(CLI::IsMember(shade::names(shade::precisions)));
    render->add_option("--kernel", kernel, described(shade::kernel_choices))
        ->check(CLI::IsMember(shade::names(shade::kernel_choices)));
    render->add_option("--sort", sort,
                       "Transparency order: " + shade::names_of<shade::TransparencySort>() +
                           " (default triangle; overrides transparency.sort)");
    render->add_option("--blend", blend,
                       "Transparency blend: " + shade::names_of<shade::BlendMode>() + " (default over)");
    render->add_option("--threads", threads, "Worker threads; 0 = one per hardware thread");
    render->add_option("--memory-limit", memory_limit,
                       "Refuse a render needing more than this many GiB (default: 3/4 of the memory)");
    render->add_option("--stats", stats_format, "Print render statistics to stdout: json")
        ->check(CLI::IsMember({"json"}));
    render->add_option("--camera", camera,
                       "A glTF camera of the file, by name or number (0, 1, ...: as `shade info` lists them)");
    render->add_option("--eye", eye, "X,Y,Z: the camera's position (with --target)");
    render->add_option("--target", target, "X,Y,Z: the point the camera looks at (with --eye)");
    render->add_option("--up", up, "X,Y,Z: the camera's up direction (default 0,1,0)");
    render->add_option("--fov", fov, "Vertical field of view in degrees");
    render->add_option("--orbit", orbit,
                       "N or N:AXIS:DEGREES: a turntable of N frames about the camera's target (default y, 360), "
                       "from one loaded scene, to frame patterns (default out/<scene>.####.exr and .png)");
    render->add_flag("--resume", render_resume, "With --orbit: skip the frames whose files are up to date");
    render->add_option("--set", render_set, set_help);
    render->add_flag("--print-config", print_config,
                     "Print the config the render would use (the file with every flag laid over it, defaults "
                     "included) as JSON, and exit without rendering");
    render->add_flag("-q,--quiet", quiet, "Print no warnings and no progress bar");

    // shade batch
    std::string batch_file, batch_shard = "0/1", batch_log;
    int batch_threads = 0, batch_jobs = 0;
    bool batch_resume = false, batch_quiet = false, batch_list = false;
    CLI::App* batch =
        app.add_subcommand("batch", "Render the jobs of a batch file (a list, or scenes x configs), all cores busy");
    batch
        ->add_option("jobs", batch_file,
                     "Batch file (.yaml, .yml or .json): jobs: [...] and/or product: {scenes, configs}")
        ->required();
    batch->add_option("--shard", batch_shard,
                      "Run shard I of N (0 <= I < N): the jobs at positions I, I+N, I+2N, ... "
                      "e.g. --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT");
    batch->add_flag("--resume", batch_resume,
                    "Skip jobs whose outputs record the hash of their inputs as they are now");
    batch->add_option("--log", batch_log, "Write the JSON-lines log (one line per job) to this file instead of stdout");
    batch->add_option("--threads", batch_threads, "Worker threads in all; 0 = one per hardware thread");
    batch->add_option(
        "--jobs", batch_jobs,
        "Jobs at once; 0 (default) = one per thread (a job over 3.4e7 samples runs alone on all threads)");
    batch->add_flag("--list", batch_list, "Print the shard's jobs (index, name, scene, config) and render nothing");
    batch->add_flag("-q,--quiet", batch_quiet, "No progress on stderr");

    // shade info
    std::string info_scene;
    bool info_json = false;
    CLI::App* info =
        app.add_subcommand("info", "Describe a scene: nodes, meshes, counts, materials, cameras, lights, bounds");
    info->add_option("scene", info_scene, "glTF 2.0 scene (.gltf or .glb)")->required();
    info->add_flag("--json", info_json, "Print JSON instead of text");

    // shade convert
    std::string convert_in, convert_out;
    OutputFlags convert_flags;
    CLI::App* convert = app.add_subcommand("convert", "Apply a display transform to an existing EXR (no re-render)");
    convert->add_option("input", convert_in, "Linear image to read (.exr)")->required();
    convert->add_option("output", convert_out, "Display image to write (.png, .jpg, .tif)")->required();
    add_display_flags(convert, convert_flags);

    // shade chart
    OutputFlags chart_flags;
    int chart_width = 1024, chart_height = 256, chart_steps = 11;
    CLI::App* chart =
        app.add_subcommand("chart", "Write the lecture's gamma test chart (linear vs perceptually even ramps)");
    chart->add_option("-o,--output", chart_flags.hdr, "Linear chart (.exr)");
    chart->add_option("--display", chart_flags.display,
                      "Display chart (.png, ...); default out/gamma-chart.png when no output is named");
    chart->add_option("--width", chart_width, "Width in pixels (default 1024)");
    chart->add_option("--height", chart_height, "Height in pixels (default 256)");
    chart->add_option("--steps", chart_steps, "Steps of the stepped ramps (default 11: 0, 0.1, ..., 1)");
    add_display_flags(chart, chart_flags);

    // shade compare
    shade::CompareJob compare_job;
    std::string compare_config, compare_variants, compare_out = "out/compare";
    std::vector<std::string> vary, compare_set;
    OutputFlags compare_flags;
    int compare_width = 0, compare_height = 0, compare_samples = 1;
    CLI::App* compare =
        app.add_subcommand("compare", "Render variants of a scene side by side, measured against a baseline");
    compare->add_option("scene", compare_job.scene, "glTF 2.0 scene (.gltf or .glb)")->required();
    compare->add_option("-c,--config", compare_config, "Lighting config shared by all variants");
    compare->add_option("--vary", vary,
                        "KEY=V1,V2,...: vary a setting (repeatable; the variants are the cartesian product). Keys: " +
                            shade::variant_key_list() +
                            ", or any key of the config file (image.width, fog.density, ...)");
    compare->add_option("--variants", compare_variants, "YAML/JSON file listing named variants instead of --vary");
    compare->add_option("--baseline", compare_job.baseline,
                        "The variant the others are measured against (default: the first)");
    compare->add_option("-o,--output", compare_out,
                        "Folder for the EXRs, sheet.png, diff-*.png, table.md and table.json (default out/compare)");
    compare->add_option("--width", compare_width, "Image width in pixels");
    compare->add_option("--height", compare_height, "Image height in pixels");
    compare->add_option("--samples", compare_samples, "Samples per pixel for every variant (a variant may vary it)");
    compare->add_option("--set", compare_set, std::string(set_help) + "; for every variant, before its own");
    compare
        ->add_option("--repeats", compare_job.repeats,
                     "Timed renders per variant after a warm-up; the time column is their median, the spread "
                     "their range (default 5)")
        ->check(CLI::Range(1, 1000));
    add_display_flags(compare, compare_flags);

    // shade trade
    shade::TradeStudy study;
    std::string trade_out = "out/trade";
    CLI::App* trade =
        app.add_subcommand("trade", "Measure the speed/accuracy trade of every knob against a float64 reference");
    trade->add_option("model", study.model, "A glTF model for a shading-mode study at its own density (optional)");
    trade->add_option("-o,--output", trade_out, "Folder for trade.csv and trade.json (default out/trade)");
    trade->add_option("--width", study.width, "Image width (default 320)");
    trade->add_option("--height", study.height, "Image height (default 240)");
    trade->add_option("--samples", study.samples,
                      "Samples per pixel of every point outside the samples study (default 16)");
    trade->add_option("--reference-samples", study.reference_samples,
                      "Samples per pixel of the reference (default 64)");
    trade->add_option("--repeats", study.repeats, "Renders per point; the median time is kept (default 3)");
    trade->add_option("--threads", study.threads, "Worker threads; 0 = one per hardware thread");

    try {
        app.parse(argc, argv);
    } catch (const CLI::Success& e) {  // --help, --help-all, --version: CLI11 prints them
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        // One line in the format of every other error, not CLI11's two.
        std::string message = e.what();
        const std::string conversion = "Could not convert: ";
        if (const auto eq = message.find(" = "); message.rfind(conversion, 0) == 0 && eq != std::string::npos) {
            message = message.substr(conversion.size(), eq - conversion.size()) + ": cannot read '" +
                      message.substr(eq + 3) + "' (not a number, or out of range)";
        }
        print_error("arguments", message + " (see --help)");
        return exit_bad_input;
    }

    try {
        if (*info) {
            const nlohmann::json description =
                shade::describe_scene(shade::load_gltf(info_scene, {true}));  // no image decoded
            if (info_json)
                std::cout << description.dump(2) << "\n";
            else
                print_info_text(description);
            return exit_ok;
        }
        if (*convert) {
            const shade::OutputSettings settings = shade::output_settings(output_settings_from(convert, convert_flags));
            shade::convert_image(convert_in, convert_out, settings);
            return exit_ok;
        }
        if (*compare) {
            if (!compare_config.empty()) compare_job.config = compare_config;
            compare_job.out_dir = compare_out;
            compare_job.base = output_settings_from(compare, compare_flags);
            add_setting(compare_job.base, compare, "--width", "image.width", std::to_string(compare_width));
            add_setting(compare_job.base, compare, "--height", "image.height", std::to_string(compare_height));
            add_setting(compare_job.base, compare, "--samples", "image.samples", std::to_string(compare_samples));
            add_set_entries(compare_job.base, compare_set);
            compare_job.vary_origin = "--vary";
            if (!compare_variants.empty() && !vary.empty())
                throw shade::InputError("arguments", "give --vary or --variants, not both");
            if (!compare_variants.empty()) compare_job.variants = shade::load_variants(compare_variants);
            for (const std::string& v : vary) {
                const auto eq = v.find('=');
                if (eq == std::string::npos || eq == 0)
                    throw shade::InputError("arguments", "--vary " + v + ": expected KEY=V1,V2,...");
                std::vector<std::string> values;
                std::size_t start = eq + 1;
                for (std::size_t comma; (comma = v.find(',', start)) != std::string::npos; start = comma + 1)
                    values.push_back(v.substr(start, comma - start));
                values.push_back(v.substr(start));
                compare_job.vary.emplace_back(v.substr(0, eq), values);
            }
            const shade::CompareResult r = shade::run_compare(compare_job);
            std::cout << r.markdown;
            std::cerr << "shade: wrote " << r.written.size() << " files to " << compare_job.out_dir.string() << "\n";
            return exit_ok;
        }
        if (*trade) {
            const shade::TradeResult r = shade::run_trade_study(study);
            shade::write_text_file(std::filesystem::path(trade_out) / "trade.csv", r.csv());
            shade::write_text_file(std::filesystem::path(trade_out) / "trade.json", r.json().dump(2) + "\n");
            std::printf("reference: %.1f ms; %zu points written to %s/trade.{csv,json}\n", r.reference_ms,
                        r.points.size(), trade_out.c_str());
            std::printf("\n%s", r.summary().c_str());
            return exit_ok;
        }
        if (*batch)
            return run_batch_command(batch_file, batch_shard, batch_log, batch_threads, batch_jobs, batch_resume,
                                     batch_quiet, batch_list);
        if (*chart) {
            shade::OutputSettings settings = shade::output_settings(output_settings_from(chart, chart_flags));
            if (!settings.hdr && !settings.display) settings.display = "out/gamma-chart.png";
            for (const auto& p : shade::write_gamma_chart(chart_width, chart_height, chart_steps, settings)) {
                std::cerr << "shade: wrote " << p.string() << "\n";
            }
            return exit_ok;
        }
        if (!config_path.empty()) job.config = config_path;
        std::vector<shade::Setting>& s = job.settings;
        s = output_settings_from(render, render_out);
        add_setting(s, render, "--width", "image.width", std::to_string(width));
        add_setting(s, render, "--height", "image.height", std::to_string(height));
        add_setting(s, render, "--samples", "image.samples", std::to_string(samples));
        add_setting(s, render, "--threads", "threads", std::to_string(threads));
        add_setting(s, render, "--memory-limit", "memory_limit_gib", number_text(memory_limit));
        add_setting(s, render, "--shading", "shading.mode", shading);
        add_setting(s, render, "--specular", "shading.specular", specular);
        add_setting(s, render, "--precision", "shading.precision", precision);
        add_setting(s, render, "--kernel", "shading.kernel", kernel);
        add_setting(s, render, "--sort", "transparency.sort", sort);
        add_setting(s, render, "--blend", "transparency.blend", blend);
        add_setting(s, render, "--camera", "camera.gltf_camera", camera);
        // "X,Y,Z" on the command line, a list to the decoder.
        add_setting(s, render, "--eye", "camera.eye", "[" + eye + "]");
        add_setting(s, render, "--target", "camera.target", "[" + target + "]");
        add_setting(s, render, "--up", "camera.up", "[" + up + "]");
        add_setting(s, render, "--fov", "camera.fov_y", number_text(fov));
        add_set_entries(s, render_set);
        if (render_resume && orbit.empty()) throw shade::InputError("arguments", "--resume goes with --orbit");
        if (!orbit.empty() && !print_config)
            return run_orbit_command(job, shade::parse_orbit(orbit, "--orbit"), render_resume, quiet);
        if (print_config) {
            std::cout << shade::config_to_json(shade::resolve_config(job)).dump(2) << "\n";
            return exit_ok;
        }
        // A bar on stderr for renders that last (a terminal only; --quiet: none).
        const auto tiles = std::make_shared<shade::RenderProgress>();
        job.progress = tiles.get();
        const bool bar = shade_cli::Progress::choose(quiet) == shade_cli::Progress::Mode::bar;
        shade_cli::Progress progress(bar ? shade_cli::Progress::Mode::bar : shade_cli::Progress::Mode::quiet, 1,
                                     std::chrono::milliseconds(1000));
        progress.started(job.scene.filename().string(), tiles);
        const auto job_started = std::chrono::steady_clock::now();
        shade::JobResult result = shade::run_render_job(job);
        progress.stop();
        if (!quiet) {
            for (const std::string& w : result.warnings) std::cerr << "shade: warning: " << w << "\n";
        }
        if (stats_format == "json") {
            add_process_times(result.stats, startup_ms, main_entered, job_started);
            std::cout << result.stats.dump(2) << "\n";
        }
        return exit_ok;
    } catch (const shade::InputError& e) {
        print_error(e.stage(), e.what());
        return exit_bad_input;
    } catch (const shade::RuntimeFailure& e) {
        print_error(e.stage(), e.what());
        return exit_failure;
    } catch (const std::exception& e) {
        print_error("internal", e.what());
        return exit_failure;
    }
}
