#include "core/output/output_files.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstring>
#include <mutex>
#include <optional>
#include <set>

#include "core/util/error.h"

namespace shade {
namespace {

/// Temporary files this process owns. commit_all holds the mutex for its whole
/// run, so remove_temporary_files (a signal) never sees half the outputs moved.
struct Registry {
    std::mutex mutex;
    std::set<std::string> live;
    bool closing = false;
};
Registry& registry() {
    static Registry r;
    return r;
}

std::string errno_text(int error) { return std::strerror(error); }

/// This host's name as it appears in temporary names (no '/').
const std::string& host_tag() {
    static const std::string tag = [] {
        char name[256] = {};
        if (::gethostname(name, sizeof name - 1) != 0 || name[0] == '\0') return std::string("host");
        std::string t = name;
        for (char& c : t) {
            if (c == '/' || static_cast<unsigned char>(c) < 0x21) c = '_';
        }
        return t;
    }();
    return tag;
}

/// `.<name>.tmp`, what every temporary name of `target` starts with. Built by
/// appending: GCC 12 misreports `"." + std::string&&` (-Wrestrict, bug 105651).
std::string temp_prefix(const std::filesystem::path& target) {
    std::string prefix = ".";
    prefix += target.filename().string();
    prefix += ".tmp";
    return prefix;
}

/// `.<name>.tmp-<host>-<pid>-<n><ext>`: hidden, in the target's folder (so the rename
/// is atomic), unique per host, process and attempt, telling a later run whose it
/// is, and ending in the real extension for tools that look at names.
std::filesystem::path temp_name_for(const std::filesystem::path& target) {
    static std::atomic<unsigned long long> counter{0};
    std::string name = temp_prefix(target);
    name += "-" + host_tag() + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
    name += target.extension().string();
    return target.parent_path() / name;
}

/// Creates the temporary file and registers it in one step under the registry's lock,
/// so that remove_temporary_files never misses a file created as it runs. The fd, or
/// the reason it could not be created.
int create_registered(const std::filesystem::path& temp, std::string& failure) {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    if (r.closing) {
        failure = "the process is ending; nothing more is written";
        return -1;
    }
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0)
        failure = "cannot create " + temp.filename().string() + ": " + errno_text(errno);
    else
        r.live.insert(temp.string());
    return fd;
}

void unregister_temp(const std::filesystem::path& temp) {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    r.live.erase(temp.string());
}

void ensure_parent(const std::filesystem::path& path) {
    const std::filesystem::path parent = path.parent_path();
    if (parent.empty()) return;
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec)
        throw RuntimeFailure(output_stage,
                             path.string() + ": cannot create folder " + parent.string() + ": " + ec.message());
}

/// Writes all of `bytes` to `fd`, however many write() calls it takes: 0, or the errno
/// of the call that failed (a write of nothing counts as a full disk).
int write_all(int fd, std::string_view bytes) {
    for (std::size_t done = 0; done < bytes.size();) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return n < 0 ? errno : ENOSPC;
        done += std::size_t(n);
    }
    return 0;
}

/// Writes all of `bytes` to `fd`, fsyncs and closes it; the reason on failure.
std::optional<std::string> write_whole_file(int fd, std::string_view bytes) {
    std::optional<std::string> failure;
    if (const int error = write_all(fd, bytes)) failure = "cannot write: " + errno_text(error);
    // Without fsync a power loss after the rename could leave the name on an empty file.
    if (!failure && ::fsync(fd) != 0) failure = "cannot flush to disk: " + errno_text(errno);
    if (::close(fd) != 0 && !failure) failure = "cannot close: " + errno_text(errno);
    return failure;
}

/// Makes the renames in `folder` durable. A failure is not reported: the files are
/// in place by then, and undoing finished renames would lose more than it saves.
void fsync_folder(const std::filesystem::path& folder) {
    const int fd = ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return;
    ::fsync(fd);
    ::close(fd);
}

bool all_digits(std::string_view s) {
    if (s.empty()) return false;
    for (char c : s) {
        if (c < '0' || c > '9') return false;
    }
    return true;
}

/// Whether a temporary file of `target` named `file_name` belongs to no live run.
bool is_stale(const std::filesystem::path& target, const std::string& file_name, const std::filesystem::path& path) {
    const std::string prefix = temp_prefix(target);
    const std::string ext = target.extension().string();
    if (file_name.size() <= prefix.size() + ext.size() || file_name.compare(0, prefix.size(), prefix) != 0 ||
        file_name.compare(file_name.size() - ext.size(), ext.size(), ext) != 0) {
        return false;
    }
    const std::string_view middle =
        std::string_view(file_name).substr(prefix.size(), file_name.size() - prefix.size() - ext.size());
    std::error_code ec;
    const auto age = std::filesystem::file_time_type::clock::now() - std::filesystem::last_write_time(path, ec);
    if (ec) return false;
    // Earlier versions named them `.<name>.tmp<digits><ext>`, with no owner: an hour is
    // far longer than any write takes.
    if (all_digits(middle)) return age > std::chrono::hours(1);
    if (middle.empty() || middle[0] != '-') return false;
    const auto last = middle.rfind('-');
    const auto pid_dash = last == 0 ? std::string_view::npos : middle.rfind('-', last - 1);
    if (pid_dash == std::string_view::npos || pid_dash == 0) return false;
    const std::string_view host = middle.substr(1, pid_dash - 1);
    const std::string_view pid_text = middle.substr(pid_dash + 1, last - pid_dash - 1);
    if (!all_digits(pid_text) || !all_digits(middle.substr(last + 1))) return false;
    if (host != host_tag()) return age > std::chrono::hours(24);  // another machine's: no way to ask it
    long pid = 0;
    std::from_chars(pid_text.data(), pid_text.data() + pid_text.size(), pid);
    if (pid == ::getpid()) return registry().live.count(path.string()) == 0;
    return ::kill(pid_t(pid), 0) != 0 && errno == ESRCH;
}

/// remove_stale_temporaries with the registry's mutex held.
std::size_t remove_stale_locked(const std::filesystem::path& target);

}  // namespace

PendingFile::PendingFile(std::filesystem::path target, std::string_view bytes) : target_(std::move(target)) {
    ensure_parent(target_);
    temp_ = temp_name_for(target_);
    std::string create_failure;
    const int fd = create_registered(temp_, create_failure);
    if (fd < 0) {
        owned_ = false;
        throw RuntimeFailure(output_stage, target_.string() + ": " + create_failure);
    }
    if (const auto failure = write_whole_file(fd, bytes)) {
        ::unlink(temp_.c_str());
        unregister_temp(temp_);
        owned_ = false;
        throw RuntimeFailure(output_stage, target_.string() + ": " + *failure);
    }
}

PendingFile::PendingFile(PendingFile&& other) noexcept
    : target_(std::move(other.target_)), temp_(std::move(other.temp_)), owned_(other.owned_) {
    other.owned_ = false;
}

PendingFile::~PendingFile() {
    if (!owned_) return;
    ::unlink(temp_.c_str());
    unregister_temp(temp_);
}

void commit_all(std::vector<PendingFile>& files) {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    std::set<std::filesystem::path> targets;
    for (const PendingFile& f : files) {
        if (!f.owned_) throw RuntimeFailure(output_stage, f.target_.string() + ": committed twice (a bug)");
        std::error_code ec;
        if (std::filesystem::is_directory(f.target_, ec))
            throw RuntimeFailure(output_stage, f.target_.string() + ": is a folder");
        if (!targets.insert(std::filesystem::absolute(f.target_).lexically_normal()).second) {
            throw RuntimeFailure(output_stage, f.target_.string() + ": named as two outputs");
        }
    }
    // The earlier file of each target stays reachable under a second name until every
    // rename succeeded, so a failure part way puts all of them back.
    struct Step {
        std::filesystem::path backup;
        bool had_backup = false;
    };
    std::vector<Step> steps(files.size());
    auto drop_backups = [&](std::size_t count) {
        for (std::size_t i = 0; i < count; ++i) {
            if (steps[i].had_backup) ::unlink(steps[i].backup.c_str());
        }
    };
    for (std::size_t i = 0; i < files.size(); ++i) {
        PendingFile& f = files[i];
        struct stat st {};
        if (::lstat(f.target_.c_str(), &st) == 0) {
            steps[i].backup = temp_name_for(f.target_);
            // A hard link is free; where the filesystem has none, that file cannot be put back.
            steps[i].had_backup = ::link(f.target_.c_str(), steps[i].backup.c_str()) == 0;
        }
        if (::rename(f.temp_.c_str(), f.target_.c_str()) != 0) {
            const int error = errno;
            for (std::size_t j = 0; j < i; ++j) {
                if (steps[j].had_backup)
                    ::rename(steps[j].backup.c_str(), files[j].target_.c_str());
                else
                    ::unlink(files[j].target_.c_str());
            }
            if (steps[i].had_backup) ::unlink(steps[i].backup.c_str());
            drop_backups(i);
            throw RuntimeFailure(output_stage, f.target_.string() +
                                                   ": cannot move the finished file into place: " + errno_text(error) +
                                                   (i > 0 ? " (the outputs moved before it were put back)" : ""));
        }
    }
    drop_backups(files.size());
    std::set<std::filesystem::path> folders;
    for (PendingFile& f : files) {
        f.owned_ = false;
        r.live.erase(f.temp_.string());
        folders.insert(f.target_.parent_path());
    }
    for (const auto& folder : folders) fsync_folder(folder);
    for (const PendingFile& f : files) remove_stale_locked(f.target_);
}

void commit(PendingFile file) {
    std::vector<PendingFile> one;
    one.push_back(std::move(file));
    commit_all(one);
}

void write_text_file(const std::filesystem::path& path, std::string_view text) { commit(PendingFile(path, text)); }

void remove_temporary_files() {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    r.closing = true;
    for (const std::string& temp : r.live) ::unlink(temp.c_str());
    r.live.clear();
}

std::size_t remove_stale_temporaries(const std::filesystem::path& target) {
    std::lock_guard lock(registry().mutex);
    return remove_stale_locked(target);
}

namespace {

std::size_t remove_stale_locked(const std::filesystem::path& target) {
    const std::filesystem::path folder =
        target.parent_path().empty() ? std::filesystem::path(".") : target.parent_path();
    std::error_code ec;
    std::size_t removed = 0;
    for (std::filesystem::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (is_stale(target, name, it->path()) && ::unlink(it->path().c_str()) == 0) ++removed;
    }
    return removed;
}

}  // namespace

LineFile::LineFile(const std::filesystem::path& path) : path_(path) {
    ensure_parent(path);
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd_ < 0) throw RuntimeFailure(output_stage, path.string() + ": cannot write: " + errno_text(errno));
}

LineFile::~LineFile() {
    if (fd_ >= 0) ::close(fd_);
}

std::optional<std::string> LineFile::append(std::string_view line) {
    if (fd_ < 0) return "closed";
    std::string text(line);
    text += '\n';
    if (const int error = write_all(fd_, text)) {
        ::ftruncate(fd_, off_t(size_));  // no half line (a FIFO cannot be cut: nothing to do)
        ::lseek(fd_, off_t(size_), SEEK_SET);
        return path_.string() + ": cannot write: " + errno_text(error);
    }
    size_ += text.size();
    return std::nullopt;
}

std::optional<std::string> LineFile::close() {
    if (fd_ < 0) return std::nullopt;
    struct stat st {};
    std::optional<std::string> failure;
    if (::fstat(fd_, &st) == 0 && S_ISREG(st.st_mode) && ::fsync(fd_) != 0) {
        failure = path_.string() + ": cannot flush to disk: " + errno_text(errno);
    }
    if (::close(fd_) != 0 && !failure) failure = path_.string() + ": cannot close: " + errno_text(errno);
    fd_ = -1;
    return failure;
}

}  // namespace shade
