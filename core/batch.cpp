#include "core/batch.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <mutex>
#include <optional>
#include <thread>

#include "core/error.h"
#include "core/parallel.h"

namespace shade {

Shard parse_shard(const std::string& text) {
    const auto slash = text.find('/');
    Shard s;
    auto number = [&](std::string_view part, int& out) {
        const auto r = std::from_chars(part.data(), part.data() + part.size(), out);
        return r.ec == std::errc() && r.ptr == part.data() + part.size();
    };
    const std::string_view all(text);
    if (slash == std::string::npos || !number(all.substr(0, slash), s.index) || !number(all.substr(slash + 1), s.count) ||
        s.count < 1 || s.index < 0 || s.index >= s.count) {
        throw InputError("arguments", "--shard: expected I/N with 0 ≤ I < N (e.g. 0/4), got '" + text + "'");
    }
    return s;
}

std::vector<std::size_t> shard_jobs(std::size_t job_count, const Shard& shard) {
    std::vector<std::size_t> out;
    for (std::size_t i = std::size_t(shard.index); i < job_count; i += std::size_t(shard.count)) out.push_back(i);
    return out;
}

RenderJob make_render_job(const BatchJobSpec& spec) {
    RenderJob job;
    job.scene = spec.scene;
    job.config = spec.config;
    for (const auto& [key, value] : spec.settings) apply_variant_setting(job.overrides, key, value);
    if (!spec.hdr.empty()) job.overrides.hdr = spec.hdr;
    if (!spec.display.empty()) job.overrides.display = spec.display;
    return job;
}

nlohmann::json JobRecord::to_json() const {
    nlohmann::json j = {{"job", index}, {"name", name}, {"status", status}, {"time_ms", time_ms}, {"outputs", outputs}};
    if (!inputs_hash.empty()) j["inputs_hash"] = inputs_hash;
    if (!warnings.empty()) j["warnings"] = warnings;
    if (!error.empty()) j["error"] = error;
    return j;
}

namespace {

using Clock = std::chrono::steady_clock;

/// A job of the shard with its config read once: for the scheduling, the resume
/// check and the render alike. `error` holds why it could not be read.
struct PreparedJob {
    std::size_t index = 0;
    RenderJob job;
    std::optional<Config> config;
    std::string error;
};

PreparedJob prepare(const BatchJobSpec& spec, std::size_t index) {
    PreparedJob p;
    p.index = index;
    try {
        p.job = make_render_job(spec);
        p.config = resolve_config(p.job);
    } catch (const std::exception& e) {
        p.error = e.what();
    }
    return p;
}

/// One job, start to end; never throws (a failure is the record's status).
JobRecord run_one(const BatchJobSpec& spec, PreparedJob& prepared, const BatchOptions& options, int threads,
                  const BatchObserver& observer) {
    JobRecord rec;
    rec.index = prepared.index;
    rec.name = spec.name;
    const auto start = Clock::now();
    const auto progress = std::make_shared<RenderProgress>();
    try {
        if (!prepared.config) throw InputError("config", prepared.error);
        Config& config = *prepared.config;
        config.threads = threads;
        prepared.job.progress = progress.get();
        if (options.resume && outputs_up_to_date(prepared.job, config)) {
            rec.status = "skipped";
            if (config.output.hdr) rec.outputs.push_back(config.output.hdr->string());
            if (config.output.display) rec.outputs.push_back(config.output.display->string());
        } else {
            if (observer.started) observer.started(spec, progress);
            JobResult result = run_render_job(prepared.job, config);
            rec.status = "done";
            rec.inputs_hash = result.inputs_hash;
            rec.warnings = result.warnings;
            for (const auto& p : result.written) rec.outputs.push_back(p.string());
        }
    } catch (const std::exception& e) {
        rec.status = "failed";
        rec.error = spec.where + ": job '" + spec.name + "': " + e.what();
        rec.outputs.clear();
    }
    rec.time_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    return rec;
}

/// Shaded samples of the job (0 when its config could not be read: it fails at once).
double job_samples(const PreparedJob& p) {
    return p.config ? double(p.config->width) * double(p.config->height) * double(p.config->samples) : 0.0;
}

}  // namespace

BatchSummary run_batch(const BatchFile& batch, const BatchOptions& options, const BatchObserver& observer) {
    const std::vector<std::size_t> mine = shard_jobs(batch.jobs.size(), options.shard);
    const int hardware = int(std::max(1u, std::thread::hardware_concurrency()));
    const int threads = options.threads > 0 ? options.threads : hardware;

    std::vector<PreparedJob> prepared;
    prepared.reserve(mine.size());
    for (std::size_t i : mine) prepared.push_back(prepare(batch.jobs[i], i));

    // Huge jobs one at a time on every thread; the rest side by side.
    std::vector<PreparedJob*> big, small;
    for (PreparedJob& p : prepared) {
        const bool side_by_side_ok = options.parallel_jobs == 0 ? job_samples(p) <= huge_job_samples : options.parallel_jobs > 1;
        (side_by_side_ok ? small : big).push_back(&p);
    }
    // Fewer jobs than threads: the spare threads go to the jobs' tiles.
    const int side_by_side = std::max(1, std::min<int>(options.parallel_jobs > 0 ? options.parallel_jobs : threads, int(small.size())));

    std::vector<JobRecord> records(batch.jobs.size());
    std::mutex report;
    auto finish = [&](JobRecord rec) {
        std::lock_guard lock(report);
        if (observer.finished) observer.finished(rec);
        records[rec.index] = std::move(rec);
    };
    BatchObserver locked = observer;
    locked.started = [&](const BatchJobSpec& job, std::shared_ptr<RenderProgress> progress) {
        std::lock_guard lock(report);
        if (observer.started) observer.started(job, std::move(progress));
    };
    for (PreparedJob* p : big) finish(run_one(batch.jobs[p->index], *p, options, threads, locked));
    const int per_job = std::max(1, threads / side_by_side);
    parallel_for(small.size(), side_by_side, [&](std::size_t k) {
        finish(run_one(batch.jobs[small[k]->index], *small[k], options, per_job, locked));
    });

    BatchSummary summary;
    for (std::size_t i : mine) {
        JobRecord& r = records[i];
        summary.done += r.status == "done";
        summary.skipped += r.status == "skipped";
        summary.failed += r.status == "failed";
        summary.records.push_back(std::move(r));
    }
    return summary;
}

}  // namespace shade
