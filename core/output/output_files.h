// Output files that appear whole or not at all. Every output is encoded in memory,
// written to a hidden temporary file in its target folder with every write checked,
// fsynced, and renamed into place only when all outputs of the run are complete
// (commit_all). Temporary files are registered so that a signal handler can remove
// them, and a commit removes the temporaries that killed runs left of its targets.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace shade {

/// Bytes on disk under a temporary name next to `target`; the destructor removes
/// them unless a commit moved them into place.
class PendingFile {
public:
    /// Creates the target's folder, writes `bytes` to the temporary file and fsyncs it.
    /// Throws RuntimeFailure("output", "<target>: <reason>") on any failed call; the
    /// temporary file is gone then and the target untouched.
    PendingFile(std::filesystem::path target, std::string_view bytes);
    ~PendingFile();
    PendingFile(const PendingFile&) = delete;
    PendingFile& operator=(const PendingFile&) = delete;
    PendingFile(PendingFile&& other) noexcept;
    PendingFile& operator=(PendingFile&&) = delete;

    const std::filesystem::path& target() const { return target_; }
    const std::filesystem::path& temp_path() const { return temp_; }

private:
    friend void commit_all(std::vector<PendingFile>& files);
    std::filesystem::path target_, temp_;
    bool owned_ = true;  ///< false once committed or moved from
};

/// Moves every file into place, or none: each target is checked first (not a folder,
/// named once), the earlier version of each is kept aside until all renames
/// succeeded and put back if one fails, and the folders are fsynced. A signal
/// arriving meanwhile waits for the commit (see remove_temporary_files). Throws
/// RuntimeFailure naming the target that failed.
void commit_all(std::vector<PendingFile>& files);

/// commit_all of one file.
void commit(PendingFile file);

/// Writes a text file atomically (temporary file, fsync, rename), creating its folder.
void write_text_file(const std::filesystem::path& path, std::string_view text);

/// Removes every temporary file a PendingFile of this process still owns, after any
/// commit under way has finished; afterwards no new one can be created or committed.
/// For a signal-handling thread just before it ends the process. Thread-safe (it
/// locks a mutex, so it must not run inside an asynchronous signal handler).
void remove_temporary_files();

/// Temporary files next to `target` left by runs that no longer exist (a process of
/// this host that is gone, or older than a day from another host). Returns how many
/// were removed; commit_all calls it for each target it moved into place.
std::size_t remove_stale_temporaries(const std::filesystem::path& target);

/// A file written as it goes, one whole line per write(), so that after a kill it
/// holds every line written so far and nothing else (a batch's log).
class LineFile {
public:
    /// Creates or truncates the file (a FIFO or /dev/stdout works too). Throws RuntimeFailure.
    explicit LineFile(const std::filesystem::path& path);
    ~LineFile();
    LineFile(const LineFile&) = delete;
    LineFile& operator=(const LineFile&) = delete;

    /// Appends `line` and a newline. On failure the file is cut back to its whole
    /// lines and the reason returned.
    std::optional<std::string> append(std::string_view line);
    /// fsyncs (regular files) and closes; the reason on failure.
    std::optional<std::string> close();

private:
    std::filesystem::path path_;
    int fd_ = -1;
    std::size_t size_ = 0;
};

}  // namespace shade
