// What this build of shade is: its version, the SIMD target the CPU runs and the
// libraries it was built with (`shade --version`).
#pragma once

#include <string>

namespace shade {

/// Lines for `--version`: "shade X.Y.Z", the SIMD target chosen (and those compiled in),
/// and each library's version.
std::string version_report();

}  // namespace shade
