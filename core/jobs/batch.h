// Batch rendering: the jobs of a batch file, a deterministic shard of them for a
// farm's scheduler to hand out, resume by inputs hash, failure isolation, and a
// JSON-lines record per job. No scheduler of our own beyond the machine's cores.
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/config/config.h"
#include "core/jobs/job.h"

namespace shade {

/// One job of a batch file: a scene, a config (or the defaults), settings as a
/// compare variant's (key = value), and outputs (default: <output_dir>/<name>.exr
/// and .png). Paths are resolved against the batch file's folder.
struct BatchJobSpec {
    std::string name;
    std::filesystem::path scene;
    std::optional<std::filesystem::path> config;
    std::vector<Setting> settings;       ///< `set:` entries (the batch's, then the job's), at their places
    std::filesystem::path hdr, display;  ///< empty: not written
    std::string where;                   ///< "jobs.yaml:12:5", for messages
};

/// A batch file: `jobs:` (a list) and/or `product:` ({scenes: [globs], configs:
/// [globs]}: every scene with every config), with `set:` and `output_dir:` for all.
/// Throws InputError naming the file and the place.
struct BatchFile {
    std::vector<BatchJobSpec> jobs;
};
BatchFile load_batch(const std::filesystem::path& path);
BatchFile parse_batch(const std::string& text, const std::filesystem::path& name);

/// Shard `index` of `count` (0 ≤ index < count): the jobs whose position in the
/// file is ≡ index (mod count). So `--shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT`
/// with `--array=0-(N-1)`, or GNU parallel's `--shard {}/N ::: 0 … N-1`, covers each job once.
struct Shard {
    int index = 0, count = 1;
};
/// Parses "I/N". Throws InputError naming `origin` (where the text was given).
Shard parse_shard(const std::string& text, const std::string& origin);
std::vector<std::size_t> shard_jobs(std::size_t job_count, const Shard& shard);

/// The render job a batch job runs (its settings applied as overrides).
RenderJob make_render_job(const BatchJobSpec& spec);

/// Why the job would fail before rendering ("job 'x': FILE: no such file", a config or
/// setting the decoder refuses, a scene that does not parse), or "" when its scene and
/// config read: what `batch --list` checks. The scene's images are not decoded.
std::string job_problem(const BatchJobSpec& spec);

struct BatchOptions {
    Shard shard;
    bool resume = false;  ///< skip jobs whose outputs record the hash of their inputs as they are
    int threads = 0;      ///< all of the machine's when 0
    /// Jobs at once: 0 picks by size (see run_batch); 1 runs them one after another.
    int parallel_jobs = 0;
};

/// What happened to one job: one line of the log.
struct JobRecord {
    std::size_t index = 0;  ///< position in the batch file
    std::string name;
    std::string status;  ///< "done", "skipped" (up to date) or "failed"
    double time_ms = 0.0;
    std::vector<std::string> outputs;
    std::vector<std::string> warnings;
    std::string error;
    std::string inputs_hash;
    nlohmann::json to_json() const;
};

/// Called from worker threads, one call at a time.
struct BatchObserver {
    /// `progress` counts the job's tiles; shared, so a display may hold it past the job's end.
    std::function<void(const BatchJobSpec& job, std::shared_ptr<RenderProgress> progress)> started;
    std::function<void(const JobRecord& record)> finished;
};

struct BatchSummary {
    std::size_t done = 0, skipped = 0, failed = 0;
    std::vector<JobRecord> records;  ///< in file order
};

/// Jobs run side by side, one thread each (all cores busy, and each job's serial
/// parts — loading, set-up, writing — overlap the others'), unless a job shades more
/// than this many samples (width × height × samples): such a job needs gigabytes, so
/// it runs alone on every thread. Measured by scripts/bench/batch_bench.sh (README, "Batch
/// rendering"): side by side is 1.6× faster for 160×120 jobs and for 1920×1080 at 4 spp.
inline constexpr double huge_job_samples = 3.4e7;

/// Runs the shard's jobs. A job that fails is recorded and the rest go on.
BatchSummary run_batch(const BatchFile& batch, const BatchOptions& options, const BatchObserver& observer);

}  // namespace shade
