#include "core/jobs/environment_map.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <tuple>

#include <farmhash.h>

#include "core/output/image_io.h"
#include "core/util/error.h"

namespace shade {
namespace {

using Key = std::tuple<std::string, std::uint64_t, float, float, int>;

std::mutex cache_mutex;
std::map<Key, std::shared_ptr<const Environment>>& cache() {
    static std::map<Key, std::shared_ptr<const Environment>> prepared;
    return prepared;
}

}  // namespace

LoadedEnvironment load_environment(const EnvironmentSettings& settings) {
    const std::filesystem::path& path = *settings.map;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw InputError("environment", "environment.map: " + path.string() + ": no such file");
    LoadedEnvironment out;
    std::ifstream in(path, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    const std::string data = bytes.str();
    out.file = {std::filesystem::absolute(path).lexically_normal().string(),
                util::Fingerprint64(data.data(), data.size())};
    const Key key{out.file.path, out.file.fingerprint, settings.intensity, settings.rotation_deg,
                  settings.specular_samples};
    {
        const std::lock_guard<std::mutex> lock(cache_mutex);
        if (auto it = cache().find(key); it != cache().end()) {
            out.environment = it->second;
            return out;
        }
    }
    const auto start = std::chrono::steady_clock::now();
    Image image;
    try {
        image = read_image(path);
    } catch (const InputError& e) {
        throw InputError("environment", std::string("environment.map: ") + e.what());
    }
    if (image.width != 2 * image.height) {
        throw InputError("environment", "environment.map: " + path.string() + " is " + std::to_string(image.width) +
                                            "×" + std::to_string(image.height) +
                                            "; an equirectangular image is twice as wide as high");
    }
    EquirectImage radiance;
    radiance.width = image.width;
    radiance.height = image.height;
    radiance.texels.reserve(image.pixels.size());
    std::size_t replaced = 0;
    for (const glm::vec4& p : image.pixels) {
        glm::vec3 c(p);
        for (int i = 0; i < 3; ++i) {
            // Radiance is finite and not negative. Lossy EXRs undershoot dark texels a
            // little below 0 (the shipped courtyard has 1,818): those become 0 silently;
            // NaN and Inf, which would light every surface, are counted and said.
            if (!std::isfinite(c[i])) {
                c[i] = 0.0f;
                ++replaced;
            } else if (c[i] < 0.0f) {
                c[i] = 0.0f;
            }
        }
        radiance.texels.push_back(c);
    }
    if (replaced > 0) {
        out.warnings.push_back("environment.map: " + path.string() + ": " + std::to_string(replaced) +
                               " NaN or Inf values taken as 0");
    }
    EnvironmentOptions options;
    options.intensity = settings.intensity;
    options.rotation_deg = settings.rotation_deg;
    options.specular_samples = settings.specular_samples;
    out.environment = std::make_shared<const Environment>(radiance, options);
    out.prepare_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    const std::lock_guard<std::mutex> lock(cache_mutex);
    cache()[key] = out.environment;
    return out;
}

}  // namespace shade
