// Progress on stderr: a bar redrawn in place when stderr is a terminal (jobs done,
// the current job's tiles, the time left), plain lines otherwise, nothing when quiet.
// Terminal output is the CLI's business, so this lives here and not in core/.
#pragma once

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "core/render/plan.h"

namespace shade_cli {

class Progress {
public:
    enum class Mode { bar, lines, quiet };

    /// The bar when stderr is a terminal, lines otherwise; `quiet` silences both.
    static Mode choose(bool quiet) { return quiet ? Mode::quiet : isatty(STDERR_FILENO) ? Mode::bar : Mode::lines; }

    /// `delay`: the bar appears only once this much time has passed (short renders stay silent).
    Progress(Mode mode, std::size_t jobs, std::chrono::milliseconds delay = std::chrono::milliseconds(0))
        : mode_(mode), jobs_(jobs), delay_(delay), start_(Clock::now()) {
        if (mode_ == Mode::bar) painter_ = std::thread([this] { paint_loop(); });
    }
    ~Progress() { stop(); }

    /// The job now rendering and its tile counter (may be called from any thread).
    void started(const std::string& name, std::shared_ptr<shade::RenderProgress> tiles) {
        std::lock_guard lock(mutex_);
        current_ = name;
        tiles_ = std::move(tiles);
    }

    /// A job ended; `line` is what the plain mode prints for it (empty: nothing, the bar moves).
    void finished(const std::string& line) {
        std::lock_guard lock(mutex_);
        ++done_;
        if (line.empty()) {
            if (mode_ == Mode::bar && shown_) paint_locked();
            return;
        }
        if (mode_ == Mode::lines) std::fprintf(stderr, "shade: [%zu/%zu] %s\n", done_, jobs_, line.c_str());
        if (mode_ == Mode::bar && shown_) {
            std::fprintf(stderr, "\r\033[K%s\n", line.c_str());  // the line above the bar
            paint_locked();
        }
    }

    void stop() {
        {
            std::lock_guard lock(mutex_);
            if (stopping_) return;
            stopping_ = true;
        }
        wake_.notify_all();
        if (painter_.joinable()) painter_.join();
        if (mode_ == Mode::bar && shown_) std::fprintf(stderr, "\r\033[K");
    }

private:
    using Clock = std::chrono::steady_clock;

    void paint_loop() {
        std::unique_lock lock(mutex_);
        while (!stopping_) {
            wake_.wait_for(lock, std::chrono::milliseconds(200));
            if (stopping_) break;
            if (Clock::now() - start_ >= delay_) paint_locked();
        }
    }

    void paint_locked() {
        shown_ = true;
        double tile_fraction = 0.0;
        std::size_t tiles_done = 0, tiles_total = 0;
        if (tiles_) {
            tiles_done = tiles_->tiles_done.load();
            tiles_total = tiles_->tiles_total.load();
            if (tiles_total > 0) tile_fraction = double(tiles_done) / double(tiles_total);
        }
        const double fraction =
            jobs_ > 0 ? (double(done_) + (done_ < jobs_ ? tile_fraction : 0.0)) / double(jobs_) : 1.0;
        const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
        constexpr int width = 30;
        const int filled = int(fraction * width);
        std::string bar(std::size_t(filled), '#');
        bar.resize(width, '.');
        char eta[32] = "--:--";
        if (fraction > 0.0 && fraction < 1.0) {
            const int left = int(elapsed / fraction * (1.0 - fraction) + 0.5);
            std::snprintf(eta, sizeof eta, "%d:%02d", left / 60, left % 60);
        }
        char tiles[48] = "";  // a job without a tile counter (compare's renders) shows none
        if (tiles_) std::snprintf(tiles, sizeof tiles, "  tiles %zu/%zu", tiles_done, tiles_total);
        std::fprintf(stderr, "\r\033[K[%s] %zu/%zu jobs%s  %s  left %s", bar.c_str(), done_, jobs_, tiles,
                     current_.c_str(), eta);
        std::fflush(stderr);
    }

    Mode mode_;
    std::size_t jobs_, done_ = 0;
    std::chrono::milliseconds delay_;
    Clock::time_point start_;
    std::mutex mutex_;
    std::condition_variable wake_;
    std::thread painter_;
    std::string current_;
    std::shared_ptr<shade::RenderProgress> tiles_;
    bool stopping_ = false, shown_ = false;
};

}  // namespace shade_cli
