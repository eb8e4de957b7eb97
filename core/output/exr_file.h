// EXR files through OpenEXR's own API. OpenImageIO would add nothing here but its
// start-up: linking it costs every run ~0.3 s in the dynamic loader (it pulls in
// ~260 shared libraries), and `shade render` writes EXR on every run.
#pragma once

#include <array>
#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/util/uninitialized.h"

namespace shade {

/// One float channel of an image being written: `base[i * stride]` is pixel i.
struct ExrChannel {
    std::string name;  ///< e.g. "R" or "diffuse.R"
    const float* base = nullptr;
    std::size_t stride = 1;  ///< in floats
};

struct ExrEncoding {
    bool half = false;
    std::string compression = "zip";  ///< none, zip, zips, piz, rle, pxr24, b44, b44a, dwaa, dwab
    int threads = 0;                  ///< OpenEXR's compression threads; 0: one per hardware thread
};

/// A file's bytes, encoded in memory before any reaches the disk (grown unwritten, and
/// on 2 MiB pages when large: a fresh 4 KiB page costs ~10 µs on the test VM).
using EncodedFile = UninitializedVector<char>;

/// The bytes of a scanline EXR holding `channels` (written as given, or as half),
/// RGBA premultiplied as EXR expects, with string attributes. Throws RuntimeFailure
/// naming `name` when OpenEXR refuses.
EncodedFile encode_exr(const std::string& name, int width, int height, const std::vector<ExrChannel>& channels,
                       const std::map<std::string, std::string>& attributes, const ExrEncoding& encoding);

/// Whether an EXR compression name is one OpenEXR writes.
bool is_exr_compression(const std::string& name);

/// An EXR's pixels as float: every channel, by name, `width * height` values each.
struct ExrPixels {
    int width = 0, height = 0;
    std::map<std::string, std::vector<float>> channels;
};

/// Reads an EXR whole. Throws InputError("input", ...) naming the file.
ExrPixels read_exr(const std::filesystem::path& path);

/// The string attributes of an EXR's header, or none when it cannot be opened.
std::optional<std::map<std::string, std::string>> exr_attributes(const std::filesystem::path& path);

/// An EXR's chromaticities (CIE xy of R, G, B and the white), or none when its header
/// has none (OpenEXR then means Rec. 709 with D65). Throws InputError naming the file.
std::optional<std::array<float, 8>> exr_chromaticities(const std::filesystem::path& path);

/// Whether the file starts as an EXR does.
bool has_exr_signature(const std::filesystem::path& path);

}  // namespace shade
