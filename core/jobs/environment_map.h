// The environment a config names (environment: {map: ...}), read and prepared for
// lighting (core/lighting/environment.h) once per file and settings in a process: a batch,
// a comparison or a Python session rendering many frames with it pays the preparation
// once. The file is fingerprinted like every input, so --resume sees it change.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/config/config.h"
#include "core/lighting/environment.h"
#include "core/scene/scene.h"

namespace shade {

struct LoadedEnvironment {
    std::shared_ptr<const Environment> environment;
    Scene::SourceFile file;   ///< its absolute path and fingerprint, for the inputs hash
    double prepare_ms = 0.0;  ///< the preparation's time; 0 when it came from the cache
    std::vector<std::string> warnings;
};

/// Reads and prepares `settings.map`. Throws InputError("environment", ...) naming the
/// file: missing, unreadable, not twice as wide as high.
LoadedEnvironment load_environment(const EnvironmentSettings& settings);

}  // namespace shade
