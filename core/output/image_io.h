// Images: EXR through OpenEXR (core/output/exr_file.h), PNG through libpng
// (core/output/png_file.h), every other format through OpenImageIO, loaded on first use
// (core/output/oiio_bridge.h). Writers encode in memory (so no codec's error path ever
// meets a full disk) and hand the bytes to a PendingFile (core/output/output_files.h):
// nothing appears under the target's name until the caller commits.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/output/colour.h"
#include "core/output/image.h"
#include "core/output/output_files.h"
#include "core/output/png_file.h"
#include "core/util/uninitialized.h"

namespace shade {

/// Extra channels of an EXR: `channels` values per pixel named `<layer>.<name>`.
struct ExrLayer {
    std::string name;                   ///< e.g. "diffuse"
    std::vector<std::string> channels;  ///< e.g. {"R", "G", "B"}
    std::vector<float> values;          ///< interleaved, channels.size() per pixel
};

struct ExrOptions {
    bool half = false;
    std::string compression = "zip";
    int threads = 0;  ///< OpenEXR's compression threads; 0: one per hardware thread
};

/// What writing an EXR did that the user should know.
struct ExrReport {
    std::size_t clamped_to_half = 0;  ///< values over 65504 written as ±65504 (half only)
};

/// Linear RGBA EXR (premultiplied, as EXR expects, which is how the framebuffer
/// holds it) plus AOV layers and string metadata. With `half`, finite values
/// beyond ±65504 are clamped to the largest half (never written as inf) and
/// counted in the report; inf and NaN stay what they are. Throws RuntimeFailure
/// naming the file on failure.
PendingFile write_exr(const std::filesystem::path& path, const Image& image, const std::vector<ExrLayer>& layers,
                      const std::map<std::string, std::string>& metadata, const ExrOptions& options,
                      ExrReport* report = nullptr);

struct DisplayOptions {
    int bits = 8;                                   ///< 8 or 16 (JPEG: 8 only)
    bool dither = true;                             ///< triangular dither before quantisation
    int png_compression = default_png_compression;  ///< png_fast or a zlib level 1-9 (PNG only)
    int threads = 1;                                ///< for the display transform and quantisation
};

/// Display image (format from the extension: .png, .jpg, .tif, ...) through the
/// display pipeline; premultiplied pixels are un-premultiplied first, and the file
/// is tagged with the colour space. Throws RuntimeFailure naming the file on failure.
/// `metadata`: text attributes (PNG keeps them; TIFF and JPEG do not).
PendingFile write_display(const std::filesystem::path& path, const Image& image, const DisplayPipeline& pipeline,
                          const DisplayOptions& options, const std::map<std::string, std::string>& metadata = {});

/// The codes a display file of `channels` (3: RGB, 4: RGBA) and `bits` holds for the
/// image: straight colour through the pipeline, quantised (options.dither, .threads).
UninitializedVector<std::uint16_t> display_codes(const Image& image, const DisplayPipeline& pipeline, int channels,
                                                 int bits, const DisplayOptions& options);

/// Whether the name is a JPEG's (.jpg or .jpeg, either case): 8 bits, no alpha.
bool is_jpeg(const std::filesystem::path& path);

/// Refuses a display image its format cannot hold (JPEG: 65500 pixels on a side; libjpeg
/// would end the process). Throws InputError("arguments", ...) naming the file.
void check_display_size(const std::filesystem::path& path, int width, int height);

/// Reads an EXR, or any image OpenImageIO reads, as float RGBA, as stored (tests and `convert`).
Image read_image(const std::filesystem::path& path);

/// A display image as written: 8- or 16-bit codes, channels per pixel, and its tags.
struct DisplayFile {
    int width = 0, height = 0, channels = 0, bits = 0;
    std::vector<std::uint16_t> codes;
    std::string colorspace;
};
DisplayFile read_display(const std::filesystem::path& path);

/// The text attributes an EXR or PNG carries (what a render recorded: see
/// core/jobs/job.h), or none for another format or a file that cannot be read.
std::optional<std::map<std::string, std::string>> recorded_attributes(const std::filesystem::path& path);

/// Whether the file decodes to its last pixel (a truncated or damaged output does not).
bool image_reads_whole(const std::filesystem::path& path);

/// Whether shade can write a display image with this name's extension.
bool can_write_image(const std::filesystem::path& path);

}  // namespace shade
