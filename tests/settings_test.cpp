// The settings' tables: every name means one value, the schema lists exactly the
// tables' names, and a name the config accepts is accepted as a flag, a variant and
// a batch `set:` with the same meaning.
#include "core/settings.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <set>

#include "core/error.h"
#include "core/exr_file.h"
#include "core/job.h"
#include "tests/test_util.h"

namespace shade {
namespace {

template <typename Enum>
void expect_round_trip() {
    std::set<std::string_view> seen;
    for (const auto& c : choices(Enum{})) {
        EXPECT_TRUE(seen.insert(c.name).second) << c.name << " twice";
        EXPECT_EQ(from_name<Enum>(c.name), c.value) << c.name;
        EXPECT_EQ(std::string_view(name_of(c.value)), c.name);
        EXPECT_FALSE(c.meaning.empty()) << c.name;
    }
    EXPECT_FALSE(from_name<Enum>("no-such-name").has_value());
}

TEST(Settings, EveryNameMeansOneValueAndBack) {
    expect_round_trip<ShadingMode>();
    expect_round_trip<SpecularModel>();
    expect_round_trip<FlatSource>();
    expect_round_trip<Precision>();
    expect_round_trip<KernelChoice>();
    expect_round_trip<TransparencySort>();
    expect_round_trip<BlendMode>();
    expect_round_trip<FogMode>();
    expect_round_trip<FogCoordinate>();
    expect_round_trip<ToneMap>();
    expect_round_trip<SceneLights>();
    EXPECT_EQ(names_of<ShadingMode>(), "flat, gouraud or phong");
    EXPECT_EQ(names_of<ShadingMode>(","), "flat, gouraud, phong");
    EXPECT_EQ(kernel_token(SpecularModel::blinn_matched), "blinn_matched");
    EXPECT_EQ(kernel_token(SpecularModel::none), "nospec");
}

template <typename Table>
std::set<std::string> name_set(const Table& table) {
    std::set<std::string> out;
    for (const auto& c : table) out.emplace(c.name);
    return out;
}

TEST(Settings, TheSchemaListsExactlyTheTablesNames) {
    std::ifstream in(test::source_dir() / "configs" / "shade-config.schema.json");
    const nlohmann::json schema = nlohmann::json::parse(in);
    auto listed = [&](const std::string& pointer) {
        std::set<std::string> out;
        for (const auto& v : schema.at(nlohmann::json::json_pointer(pointer))) out.insert(v.get<std::string>());
        return out;
    };
    EXPECT_EQ(listed("/properties/shading/properties/mode/enum"), name_set(shading_modes));
    EXPECT_EQ(listed("/$defs/material/properties/shading/enum"), name_set(shading_modes));
    EXPECT_EQ(listed("/properties/shading/properties/specular/enum"), name_set(specular_models));
    EXPECT_EQ(listed("/properties/shading/properties/flat/enum"), name_set(flat_sources));
    EXPECT_EQ(listed("/properties/shading/properties/precision/enum"), name_set(precisions));
    EXPECT_EQ(listed("/properties/shading/properties/kernel/enum"), name_set(kernel_choices));
    EXPECT_EQ(listed("/properties/scene_lights/enum"), name_set(scene_light_modes));
    EXPECT_EQ(listed("/properties/fog/properties/mode/enum"), name_set(fog_modes));
    EXPECT_EQ(listed("/properties/fog/properties/coordinate/enum"), name_set(fog_coordinates));
    EXPECT_EQ(listed("/properties/transparency/properties/sort/enum"), name_set(transparency_sorts));
    EXPECT_EQ(listed("/properties/transparency/properties/blend/enum"), name_set(blend_modes));
    EXPECT_EQ(listed("/properties/output/properties/tonemap/enum"), name_set(tone_maps));
    EXPECT_EQ(listed("/properties/output/properties/compression/enum"), name_set(exr_compressions));
}

TEST(Settings, EveryExrCompressionNamedIsOneOpenExrWrites) {
    for (const auto& c : exr_compressions) {
        EXPECT_TRUE(is_exr_compression(std::string(c.name))) << c.name;
        EXPECT_TRUE(valid_exr_compression(std::string(c.name))) << c.name;
    }
}

/// The config a setting gives: from a config file's key, and from a variant (the
/// path of flags and batch `set:` entries too: apply_variant_setting).
template <typename Enum, typename Field>
void expect_same_meaning(const std::string& config_key, const std::string& section, const std::string& variant_key, Field field) {
    for (const auto& c : choices(Enum{})) {
        const std::string name(c.name);
        const Config from_file = parse_config(section + ": {" + config_key + ": " + name + "}\n", "c.yaml");
        RenderJob job;
        apply_variant_setting(job.overrides, variant_key, name);
        EXPECT_EQ(field(from_file), c.value) << config_key << " " << name;
        EXPECT_TRUE(job.overrides.shading || job.overrides.specular || job.overrides.precision || job.overrides.kernel ||
                    job.overrides.flat || job.overrides.sort || job.overrides.blend)
            << variant_key << "=" << name << " set nothing";
    }
}

TEST(Settings, AConfigsNameIsAcceptedAsAVariantWithTheSameMeaning) {
    expect_same_meaning<ShadingMode>("mode", "shading", "shading", [](const Config& c) { return c.shading; });
    expect_same_meaning<SpecularModel>("specular", "shading", "specular", [](const Config& c) { return c.specular; });
    expect_same_meaning<Precision>("precision", "shading", "precision", [](const Config& c) { return c.precision; });
    expect_same_meaning<KernelChoice>("kernel", "shading", "kernel", [](const Config& c) { return c.kernel; });
    expect_same_meaning<FlatSource>("flat", "shading", "flat", [](const Config& c) { return c.flat_source; });
    expect_same_meaning<TransparencySort>("sort", "transparency", "sort", [](const Config& c) { return c.transparency_sort; });
    expect_same_meaning<BlendMode>("blend", "transparency", "blend", [](const Config& c) { return c.blend; });
    // The overrides, once resolved, are the config's values.
    for (const auto& c : blend_modes) {
        RenderJob job;
        apply_variant_setting(job.overrides, "blend", std::string(c.name));
        EXPECT_EQ(*job.overrides.blend, c.value);
    }
}

TEST(Settings, ABadVariantValueListsTheTablesNames) {
    RenderJob job;
    try {
        apply_variant_setting(job.overrides, "sort", "backwards");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()), "sort=backwards: expected none, object, triangle or exact");
    }
}

}  // namespace
}  // namespace shade
