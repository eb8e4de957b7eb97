#include "core/jobs/build_info.h"

#include <OpenColorIO/OpenColorIO.h>
#include <OpenEXR/OpenEXRConfig.h>
#include <hwy/highway.h>
#include <jconfig.h>
#include <libdeflate.h>
#include <png.h>

#include "core/render/shading_simd.h"

#define SHADE_STRINGIFY_(x) #x
#define SHADE_STRINGIFY(x) SHADE_STRINGIFY_(x)

namespace shade {

std::string version_report() {
    std::string targets;
    for (const std::int64_t t : simd_targets_available())
        targets += (targets.empty() ? "" : ", ") + simd_target_name(t);
    std::string out = std::string("shade ") + SHADE_VERSION + "\n";
    out += "SIMD: " + simd_target() + " (this CPU runs " + targets + ")\n";
    out += std::string("OpenEXR ") + OPENEXR_VERSION_STRING + ", OpenColorIO " + OCIO_NAMESPACE::GetVersion() +
           ", OpenImageIO " + SHADE_OIIO_VERSION + " (a module, loaded on first use), libpng " +
           png_get_libpng_ver(nullptr) + ", libjpeg-turbo " + SHADE_STRINGIFY(LIBJPEG_TURBO_VERSION) + ", libdeflate " +
           LIBDEFLATE_VERSION_STRING + ", Highway " + std::to_string(HWY_MAJOR) + "." + std::to_string(HWY_MINOR) +
           "." + std::to_string(HWY_PATCH) + "\n";
    return out;
}

}  // namespace shade
