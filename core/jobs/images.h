// The jobs that make images without a scene: `shade convert` (an existing EXR
// through a display pipeline, so colour experiments need no re-render) and `shade
// chart` (the lecture's gamma test chart). Both write all or nothing, as a render does.
#pragma once

#include <filesystem>
#include <vector>

#include "core/config/config.h"

namespace shade {

/// `shade convert`: an existing image (EXR) through a display pipeline to a display
/// file, so colour experiments need no re-render. Throws InputError / RuntimeFailure.
void convert_image(const std::filesystem::path& input, const std::filesystem::path& output,
                   const OutputSettings& settings);

/// `shade chart`: the gamma test chart as a linear EXR and/or a display image.
std::vector<std::filesystem::path> write_gamma_chart(int width, int height, int steps, const OutputSettings& settings);

}  // namespace shade
