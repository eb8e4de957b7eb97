// The settings' tables: every name means one value, the schema lists exactly the
// tables' names, and a name the config accepts is accepted as a flag, a variant and
// a batch `set:` with the same meaning.
#include "core/settings.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <regex>
#include <set>

#include "core/config.h"
#include "core/error.h"
#include "core/exr_file.h"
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
    expect_round_trip<Projection>();
    expect_round_trip<LightType>();
    expect_round_trip<Falloff>();
    EXPECT_EQ(names_of<ShadingMode>(), "flat, gouraud or phong");
    EXPECT_EQ(names_of<ShadingMode>(","), "flat, gouraud, phong");
    EXPECT_EQ(kernel_token(SpecularModel::blinn_matched), "blinn_matched");
    EXPECT_EQ(kernel_token(SpecularModel::none), "nospec");
}

template <typename Table>
std::set<std::string> name_set(const Table& table) {
    const std::vector<std::string> n = names(table);
    return {n.begin(), n.end()};
}

TEST(Settings, TheSchemaListsExactlyTheTablesNames) {
    // The build writes the lists (cli/schema_sync.cpp): the file is what it writes.
    const std::string text = test::file_bytes(test::source_dir() / "configs" / "shade-config.schema.json");
    EXPECT_EQ(schema_with_tables(text), text) << "the schema's lists are not the tables': build the target shade";
    const auto schema = nlohmann::json::parse(text);
    auto listed = [&](const std::string& pointer) {
        std::set<std::string> out;
        for (const auto& v : schema.at(nlohmann::json::json_pointer(pointer))) out.insert(v.get<std::string>());
        return out;
    };
    EXPECT_EQ(listed("/properties/shading/properties/mode/enum"), name_set(shading_modes));
    EXPECT_EQ(listed("/$defs/material/properties/shading/enum"), name_set(shading_modes));
    EXPECT_EQ(listed("/properties/output/properties/tonemap/enum"), name_set(tone_maps));
    EXPECT_EQ(listed("/properties/output/properties/aovs/items/enum"), name_set(aov_names));
    // Every table the decoder reads has its list.
    std::set<std::string> pointers;
    for (const SchemaEnum& e : schema_enums()) pointers.insert(e.pointer);
    EXPECT_EQ(pointers.size(), 17u);
    EXPECT_THROW(schema_with_tables(R"({"properties": {}})"), InputError);
}

TEST(Settings, EveryExrCompressionNamedIsOneOpenExrWrites) {
    for (const auto& c : exr_compressions) {
        EXPECT_TRUE(is_exr_compression(std::string(c.name))) << c.name;
        EXPECT_TRUE(valid_exr_compression(std::string(c.name))) << c.name;
    }
}

/// Every name of a table means the same from a config file, a variant (the path
/// of `compare` and batch `set:`) and a flag (a Setting at its flag's origin).
template <typename Enum, typename Field>
void expect_same_meaning(const std::string& config_key, const std::string& section, const std::string& variant_key,
                         Field field) {
    for (const auto& c : choices(Enum{})) {
        const std::string name(c.name);
        const Config from_file = parse_config(section + ": {" + config_key + ": " + name + "}\n", "c.yaml");
        const Config from_variant =
            load_config(std::nullopt, {variant_setting(variant_key, name, "variants.yaml:3:9")});
        const Config from_flag = load_config(std::nullopt, {{section + "." + config_key, name, "--flag"}});
        EXPECT_EQ(field(from_file), c.value) << config_key << " " << name;
        EXPECT_EQ(field(from_variant), c.value) << variant_key << "=" << name;
        EXPECT_EQ(field(from_flag), c.value) << config_key << " " << name;
    }
}

TEST(Settings, AConfigsNameIsAcceptedAsAVariantAndAFlagWithTheSameMeaning) {
    expect_same_meaning<ShadingMode>("mode", "shading", "shading", [](const Config& c) { return c.shading; });
    expect_same_meaning<SpecularModel>("specular", "shading", "specular", [](const Config& c) { return c.specular; });
    expect_same_meaning<Precision>("precision", "shading", "precision", [](const Config& c) { return c.precision; });
    expect_same_meaning<KernelChoice>("kernel", "shading", "kernel", [](const Config& c) { return c.kernel; });
    expect_same_meaning<FlatSource>("flat", "shading", "flat", [](const Config& c) { return c.flat_source; });
    expect_same_meaning<TransparencySort>("sort", "transparency", "sort",
                                          [](const Config& c) { return c.transparency_sort; });
    expect_same_meaning<BlendMode>("blend", "transparency", "blend", [](const Config& c) { return c.blend; });
    expect_same_meaning<ToneMap>("tonemap", "output", "tonemap",
                                 [](const Config& c) { return c.output.colour.tone_map; });
}

TEST(Settings, ABadValueNamesItsOriginAndTheTablesNames) {
    // The same message wherever the value was given: a file, a flag, a variant, a batch `set:`.
    auto error_of = [](const std::optional<std::filesystem::path>& file, const std::vector<Setting>& settings) {
        try {
            load_config(file, settings);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    const std::string expected = "transparency.sort: expected one of none, object, triangle, exact, got 'backwards'";
    test::TempDir dir;
    const auto file = dir.write("c.yaml", "transparency:\n  sort: backwards\n");
    EXPECT_EQ(error_of(file, {}), file.string() + ":2:9: " + expected);
    EXPECT_EQ(error_of(std::nullopt, {{"transparency.sort", "backwards", "--sort"}}), "--sort: " + expected);
    EXPECT_EQ(error_of(std::nullopt, {variant_setting("sort", "backwards", "variants.yaml:4:12")}),
              "variants.yaml:4:12: " + expected);
    EXPECT_EQ(error_of(std::nullopt, {variant_setting("sort", "backwards", "jobs.yaml:9:7")}),
              "jobs.yaml:9:7: " + expected);
    // A setting over a file replaces the file's value at that key, and only there.
    const auto good = dir.write("g.yaml", "transparency: {sort: none, blend: additive}\n");
    const Config c = load_config(good, {variant_setting("sort", "exact", "--vary")});
    EXPECT_EQ(c.transparency_sort, TransparencySort::exact);
    EXPECT_EQ(c.blend, BlendMode::additive);
    try {
        variant_setting("colour", "red", "variants.yaml:2:3");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(
                      "variants.yaml:2:3: 'colour' cannot be varied; expected one of shading, specular"),
                  std::string::npos)
            << e.what();
    }
}

}  // namespace
}  // namespace shade

namespace shade {
namespace {

TEST(Settings, NoStringInCoreNamesACommandLineFlag) {
    // Core reports the origin it was given (a flag, a file's line); only the CLI knows
    // the flags' spellings. Every string literal of core/ is checked for "--name".
    const std::regex literal(R"re("(?:[^"\\]|\\.)*")re"), flag(R"(--[a-z])");
    for (const auto& entry : std::filesystem::directory_iterator(test::source_dir() / "core")) {
        std::ifstream in(entry.path());
        int number = 0;
        for (std::string line; std::getline(in, line);) {
            ++number;
            const std::string code = line.substr(0, line.find("//"));
            for (auto m = std::sregex_iterator(code.begin(), code.end(), literal); m != std::sregex_iterator(); ++m) {
                EXPECT_FALSE(std::regex_search(m->str(), flag))
                    << entry.path().filename().string() << ":" << number << ": " << m->str();
            }
        }
    }
}

}  // namespace
}  // namespace shade
