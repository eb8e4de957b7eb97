// Helpers shared by the tests: running the shade binary, temporary folders,
// the bundled models.
#pragma once

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include <sys/wait.h>

namespace shade::test {

/// The folder the test executable is in: <build folder>/bin.
inline std::filesystem::path executable_dir() { return std::filesystem::canonical("/proc/self/exe").parent_path(); }

/// The repository: $SHADE_SOURCE_DIR (ctest sets it), else the folder above the build
/// folder. Found at run time, not compiled in, so a fresh clone's compiler cache can
/// reuse the test objects of another checkout.
inline std::filesystem::path source_dir() {
    if (const char* dir = std::getenv("SHADE_SOURCE_DIR"); dir && *dir) return dir;
    return executable_dir().parent_path().parent_path();
}
inline std::filesystem::path models_dir() { return source_dir() / "examples" / "models"; }

struct CommandResult {
    int exit_code = -1;
    std::string output;  ///< stdout and stderr together
};

/// Runs a shell command and returns its exit code and combined output.
inline CommandResult run(const std::string& command) {
    CommandResult r;
    FILE* pipe = popen((command + " 2>&1").c_str(), "r");
    if (!pipe) return r;
    std::array<char, 4096> buffer;
    std::size_t n;
    while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) r.output.append(buffer.data(), n);
    const int status = pclose(pipe);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

/// A file's bytes (empty when it cannot be read).
inline std::string file_bytes(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::string bytes;
    if (in) bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    return bytes;
}

inline std::string quote(const std::filesystem::path& p) {
    std::string q = "'";  // appended, not `"'" + string`: GCC 12 misreports that (-Wrestrict)
    q += p.string();
    q += "'";
    return q;
}

/// The shade executable built beside the tests.
inline std::string shade_command(const std::string& args) { return quote(executable_dir() / "shade") + " " + args; }

/// A fresh folder under the system temp dir, removed when the object dies.
class TempDir {
public:
    TempDir() {
        std::random_device rd;
        path_ = std::filesystem::temp_directory_path() / ("shade-test-" + std::to_string(rd()) + std::to_string(rd()));
        std::filesystem::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    const std::filesystem::path& path() const { return path_; }
    std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

    std::filesystem::path write(const std::string& name, const std::string& text) const {
        std::ofstream(path_ / name, std::ios::binary) << text;
        return path_ / name;
    }
    bool empty_except(const std::string& keep) const {
        for (const auto& entry : std::filesystem::directory_iterator(path_)) {
            if (entry.path().filename() != keep) return false;
        }
        return true;
    }

private:
    std::filesystem::path path_;
};

}  // namespace shade::test
