#include "core/config/choices.h"

#include <nlohmann/json.hpp>

#include "core/util/error.h"

namespace shade {

namespace {

template <typename Table>
SchemaEnum schema_enum(std::string pointer, const Table& table) {
    SchemaEnum e{std::move(pointer), names(table), {}};
    for (const auto& c : table) e.meanings.emplace_back(c.meaning);
    return e;
}

}  // namespace

std::vector<SchemaEnum> schema_enums() {
    return {
        schema_enum("/properties/camera/properties/projection/enum", projections),
        schema_enum("/properties/shading/properties/mode/enum", shading_modes),
        schema_enum("/properties/shading/properties/specular/enum", specular_models),
        schema_enum("/properties/shading/properties/brdf/enum", brdfs),
        schema_enum("/properties/shading/properties/flat/enum", flat_sources),
        schema_enum("/properties/shading/properties/precision/enum", precisions),
        schema_enum("/properties/shading/properties/kernel/enum", kernel_choices),
        schema_enum("/properties/scene_lights/enum", scene_light_modes),
        schema_enum("/properties/fog/properties/mode/enum", fog_modes),
        schema_enum("/properties/fog/properties/coordinate/enum", fog_coordinates),
        schema_enum("/properties/transparency/properties/sort/enum", transparency_sorts),
        schema_enum("/properties/transparency/properties/blend/enum", blend_modes),
        schema_enum("/properties/output/properties/tonemap/enum", tone_maps),
        schema_enum("/properties/output/properties/compression/enum", exr_compressions),
        schema_enum("/properties/output/properties/aovs/items/enum", aov_names),
        schema_enum("/$defs/light/properties/type/enum", light_types),
        schema_enum("/$defs/light/properties/falloff/enum", falloffs),
        schema_enum("/$defs/material/properties/shading/enum", shading_modes),
    };
}

std::string schema_with_tables(const std::string& schema) {
    // ordered_json keeps the hand-written keys in their order.
    nlohmann::ordered_json j = nlohmann::ordered_json::parse(schema);
    for (const SchemaEnum& e : schema_enums()) {
        const nlohmann::ordered_json::json_pointer at(e.pointer);
        if (!j.contains(at) || !j.at(at).is_array()) {
            throw InputError("schema", e.pointer + ": expected a list of names to replace");
        }
        j.at(at) = e.names;
        j.at(at.parent_pointer())["enumDescriptions"] = e.meanings;
    }
    return j.dump(2, ' ', false) + "\n";
}

// The enums' names, from their tables (declared beside each enum).
const char* to_string(ShadingMode mode) { return name_of(mode); }
const char* to_string(SpecularModel model) { return name_of(model); }
const char* to_string(Brdf brdf) { return name_of(brdf); }
const char* to_string(FlatSource source) { return name_of(source); }
const char* to_string(Precision precision) { return name_of(precision); }
const char* to_string(TransparencySort sort) { return name_of(sort); }
const char* to_string(BlendMode mode) { return name_of(mode); }
const char* to_string(FogMode mode) { return name_of(mode); }
const char* to_string(ToneMap curve) { return name_of(curve); }
const char* to_string(SceneLights mode) { return name_of(mode); }
const char* to_string(LightType type) { return name_of(type); }

}  // namespace shade
