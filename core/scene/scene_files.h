// The files a glTF scene names (buffers, images), read for tinygltf through its
// file-system callbacks: only from the scene's own folder or below, never larger
// than shade reads, and fingerprinted so a render's inputs hash needs no second read.
// Internal to the loader (core/scene/gltf_loader.cpp).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/scene/scene.h"

namespace shade {

/// External buffers and images larger than this are refused rather than read.
inline constexpr std::uintmax_t max_external_file_bytes = std::uintmax_t(4) << 30;

/// External files (buffers, images) may only come from the scene's own folder or
/// below it: a URI like ../../etc/passwd is refused, not read.
struct SceneSandbox {
    std::filesystem::path root;
    std::string refused;                  ///< the first URI refused, for the message
    std::vector<Scene::SourceFile> read;  ///< what was read, relative to root
};

/// tinygltf's ReadWholeFile callback; `user` is the SceneSandbox.
bool sandboxed_read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user);

}  // namespace shade
