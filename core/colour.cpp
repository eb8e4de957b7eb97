#include "core/colour.h"

#include <algorithm>
#include <charconv>
#include <cstdio>

namespace shade {

bool DisplayTransform::parse(const std::string& text) {
    if (text == "none") {
        kind = TransformKind::none;
        return true;
    }
    if (text == "srgb") {
        kind = TransformKind::srgb;
        return true;
    }
    const std::string prefix = "gamma:";
    if (text.rfind(prefix, 0) == 0) {
        const char* first = text.data() + prefix.size();
        const char* last = text.data() + text.size();
        float g = 0.0f;
        auto [ptr, ec] = std::from_chars(first, last, g);
        if (ec != std::errc() || ptr != last || !(g > 0.0f) || !std::isfinite(g)) return false;
        kind = TransformKind::gamma;
        gamma = g;
        return true;
    }
    return false;
}

std::string DisplayTransform::name() const {
    switch (kind) {
        case TransformKind::none: return "none";
        case TransformKind::srgb: return "srgb";
        case TransformKind::gamma: {
            char buf[32];
            std::snprintf(buf, sizeof buf, "gamma:%g", double(gamma));
            return buf;
        }
    }
    return "?";
}

float DisplayTransform::apply(float linear) const {
    // NaN maps to 0 so a bad pixel can never poison an 8-bit image silently
    // (the EXR keeps the value as it was).
    const float c = std::isnan(linear) ? 0.0f : std::clamp(linear, 0.0f, 1.0f);
    switch (kind) {
        case TransformKind::none: return c;
        case TransformKind::srgb: return srgb_encode(c);
        case TransformKind::gamma: return std::pow(c, 1.0f / gamma);
    }
    return c;
}

}  // namespace shade
