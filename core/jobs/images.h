// The jobs that make images without a scene: `shade convert` (an existing EXR
// through a display pipeline, so colour experiments need no re-render) and `shade
// chart` (the lecture's gamma test chart). Both write all or nothing, as a render does.
#pragma once

#include <filesystem>
#include <vector>

#include "core/config/config.h"

namespace shade {

/// The colour space `convert` took its input's pixels to be in, and how it knew.
struct ConvertSource {
    std::string colorspace;  ///< a colour space or role of the OCIO config
    std::string because;     ///< "--ocio-source", "its chromaticities", ...
};

/// `shade convert`: an existing image (EXR) through a display pipeline to a display
/// file, so colour experiments need no re-render. The pixels' colour space is the
/// settings' ocio_source when `source_given`, else the EXR's chromaticities (none:
/// OpenEXR's default, Rec. 709); chromaticities of no colour space shade knows are an
/// error asking for --ocio-source. Throws InputError / RuntimeFailure.
ConvertSource convert_image(const std::filesystem::path& input, const std::filesystem::path& output,
                            OutputSettings settings, bool source_given);

/// `shade chart`: the gamma test chart as a linear EXR and/or a display image.
std::vector<std::filesystem::path> write_gamma_chart(int width, int height, int steps, const OutputSettings& settings);

}  // namespace shade
