// Work spread over a fixed number of threads. Items are claimed through an
// atomic counter, and each item's output depends on that item alone, so the
// result is the same whatever the thread count.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace shade {

/// The threads to use for `requested`: itself, or one per hardware thread when it is 0 or less.
inline int thread_count(int requested) {
    return requested > 0 ? requested : int(std::max(1u, std::thread::hardware_concurrency()));
}

/// Calls work(i) for every i in [0, count) on up to `threads` threads; the first
/// exception thrown by any call is rethrown here after all threads stop.
template <typename Work>
void parallel_for(std::size_t count, int threads, Work&& work) {
    const std::size_t n_threads = std::min<std::size_t>(std::max(threads, 1), std::max<std::size_t>(count, 1));
    std::atomic<std::size_t> next{0};
    std::exception_ptr error;
    std::mutex error_mutex;
    auto run = [&] {
        for (std::size_t i; (i = next.fetch_add(1)) < count;) {
            try {
                work(i);
            } catch (...) {
                std::lock_guard lock(error_mutex);
                if (!error) error = std::current_exception();
                next = count;
            }
        }
    };
    std::vector<std::thread> pool;
    for (std::size_t t = 1; t < n_threads; ++t) pool.emplace_back(run);
    run();
    for (auto& t : pool) t.join();
    if (error) std::rethrow_exception(error);
}

}  // namespace shade
