#include "core/scene/scene_files.h"

#include <fstream>

#include <farmhash.h>

namespace shade {

bool sandboxed_read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
    auto* sandbox = static_cast<SceneSandbox*>(user);
    std::error_code ec;
    const std::filesystem::path file = std::filesystem::weakly_canonical(path, ec);
    const std::filesystem::path rel = file.lexically_relative(sandbox->root);
    if (ec || rel.empty() || *rel.begin() == "..") {
        if (sandbox->refused.empty()) sandbox->refused = path;
        if (err) *err += "refused to read '" + path + "': it is outside the scene's folder\n";
        return false;
    }
    // Read here rather than by tinygltf's reader, which takes a folder for a file of
    // size 2^63 − 1 and asks for that much memory.
    if (!std::filesystem::is_regular_file(file, ec)) {
        if (err) *err += "'" + path + "' is not a file\n";
        return false;
    }
    const std::uintmax_t size = std::filesystem::file_size(file, ec);
    if (ec || size > max_external_file_bytes) {
        if (err)
            *err += "'" + path + "' is larger than shade reads (" + std::to_string(max_external_file_bytes >> 30) +
                    " GiB)\n";
        return false;
    }
    std::ifstream in(file, std::ios::binary);
    out->resize(std::size_t(size));
    if (!in.read(reinterpret_cast<char*>(out->data()), std::streamsize(size))) {
        if (err) *err += "cannot read '" + path + "'\n";
        return false;
    }
    sandbox->read.push_back(
        {rel.generic_string(), util::Fingerprint64(reinterpret_cast<const char*>(out->data()), out->size())});
    return true;
}

}  // namespace shade
