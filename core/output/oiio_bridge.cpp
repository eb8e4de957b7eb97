#include "core/output/oiio_bridge.h"

#include <dlfcn.h>

#include <atomic>
#include <filesystem>
#include <mutex>

#include "core/util/error.h"

namespace shade::oiio {
namespace {

std::atomic<bool> module_loaded{false};
std::filesystem::path module_directory;  // empty: the executable's

/// Beside the executable, as the build puts it (bin/): found the same way from a
/// build tree, a test binary and a copied installation.
std::filesystem::path module_path() {
    if (!module_directory.empty()) return module_directory / "libshade_oiio.so";
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    return (ec ? std::filesystem::path(".") : exe.parent_path()) / "libshade_oiio.so";
}

const Api* load() {
    const std::filesystem::path path = module_path();
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    // dlerror() names the file itself: "<path>: cannot open shared object file: ...".
    if (!handle) {
        throw RuntimeFailure(
            "image",
            std::string(
                "cannot load OpenImageIO's module (TIFF, JPEG and other formats; keep it beside the executable): ") +
                dlerror());
    }
    auto entry = reinterpret_cast<const Api* (*)()>(dlsym(handle, "shade_oiio_api"));
    if (!entry) throw RuntimeFailure("image", path.string() + ": not shade's OpenImageIO module (no shade_oiio_api)");
    const Api* table = entry();
    if (!table || table->version != api_version) {
        throw RuntimeFailure("image", path.string() + ": built for another version of shade; rebuild it with this one");
    }
    module_loaded = true;
    return table;
}

}  // namespace

const Api& api() {
    static std::once_flag once;
    static const Api* table = nullptr;
    std::call_once(once, [] { table = load(); });
    return *table;
}

bool loaded() { return module_loaded; }

void set_module_directory(const std::filesystem::path& directory) { module_directory = directory; }

}  // namespace shade::oiio
