// Writing images through OpenImageIO. Every file is written to a temporary name
// in its target folder and renamed into place only when complete, so a failed
// or killed render never leaves a partial file or clobbers the previous one.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "core/colour.h"
#include "core/image.h"

namespace shade {

/// A file written under a temporary name; commit() renames it into place, and
/// the destructor removes it when commit() was never reached.
class PendingFile {
public:
    explicit PendingFile(std::filesystem::path target);
    ~PendingFile();
    PendingFile(const PendingFile&) = delete;
    PendingFile& operator=(const PendingFile&) = delete;
    PendingFile(PendingFile&& other) noexcept;

    const std::filesystem::path& temp_path() const { return temp_; }
    const std::filesystem::path& target() const { return target_; }
    /// Throws RuntimeFailure when the rename fails.
    void commit();

private:
    std::filesystem::path target_, temp_;
    bool committed_ = false;
};

/// Float32 RGBA linear EXR with string metadata. The pixels are premultiplied
/// by alpha as EXR expects. Throws RuntimeFailure naming the file on failure.
PendingFile write_exr(const std::filesystem::path& path, const Image& image,
                      const std::map<std::string, std::string>& metadata);

/// 8-bit display image (format from the extension: .png, .jpg, .tif, ...) through
/// the display transform. Throws RuntimeFailure naming the file on failure.
PendingFile write_display(const std::filesystem::path& path, const Image& image, const DisplayTransform& transform);

/// Reads any image OpenImageIO reads as linear float RGBA (tests and `convert`).
Image read_image(const std::filesystem::path& path);

/// Whether OpenImageIO can write a file with this name's extension.
bool can_write_image(const std::filesystem::path& path);

}  // namespace shade
