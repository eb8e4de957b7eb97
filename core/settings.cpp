#include "core/settings.h"

namespace shade {

std::string kernel_token(SpecularModel model) {
    if (model == SpecularModel::none) return "nospec";
    std::string token(name_of(model));
    for (char& c : token) c = c == '-' ? '_' : c;
    return token;
}

// The enums' names, from their tables (declared beside each enum).
const char* to_string(ShadingMode mode) { return name_of(mode); }
const char* to_string(SpecularModel model) { return name_of(model); }
const char* to_string(FlatSource source) { return name_of(source); }
const char* to_string(Precision precision) { return name_of(precision); }
const char* to_string(TransparencySort sort) { return name_of(sort); }
const char* to_string(BlendMode mode) { return name_of(mode); }
const char* to_string(FogMode mode) { return name_of(mode); }
const char* to_string(ToneMap curve) { return name_of(curve); }
const char* to_string(SceneLights mode) { return name_of(mode); }
const char* to_string(LightType type) { return name_of(type); }

bool parse_tone_map(const std::string& text, ToneMap& out) {
    const auto curve = from_name<ToneMap>(text);
    if (curve) out = *curve;
    return curve.has_value();
}

}  // namespace shade
