// One table per enumerated setting: each name a user types, the value it means and
// what it does, in one line. The config decoder, to_string, the command line's
// choices and help, the kernels' names and the schema test (tests/config/settings_test.cpp)
// all read these: a new value is a row here plus its implementation.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/lighting/fog.h"
#include "core/lighting/lights.h"
#include "core/lighting/shading_model.h"
#include "core/output/colour.h"
#include "core/scene/scene.h"

namespace shade {

template <typename Enum>
struct Choice {
    std::string_view name;
    Enum value;
    std::string_view meaning;
};

inline constexpr Choice<ShadingMode> shading_modes[] = {
    {"flat", ShadingMode::flat, "one colour per face"},
    {"gouraud", ShadingMode::gouraud, "lit at the vertices, colours interpolated"},
    {"phong", ShadingMode::phong, "normals interpolated, lit per pixel"},
};
inline constexpr Choice<SpecularModel> specular_models[] = {
    {"phong", SpecularModel::phong, "(r·v)^n"},
    {"blinn", SpecularModel::blinn, "(n·h)^n"},
    {"blinn-matched", SpecularModel::blinn_matched, "(n·h)^4n, the highlight size of phong"},
    {"blinn-normalized", SpecularModel::blinn_normalized, "(n+8)/8π·(n·h)^n, energy-normalised"},
    {"none", SpecularModel::none, "no specular term"},
};
inline constexpr Choice<Brdf> brdfs[] = {
    {"classic", Brdf::classic, "the lecture's equation: ambient, diffuse, specular, emission"},
    {"gltf", Brdf::gltf, "glTF 2.0's metallic-roughness BRDF: GGX, Smith, Schlick"},
};
inline constexpr Choice<FlatSource> flat_sources[] = {
    {"face", FlatSource::face, "lit with the face's own normal"},
    {"provoking", FlatSource::provoking, "the last vertex's colour, as OpenGL"},
};
inline constexpr Choice<Precision> precisions[] = {
    {"float", Precision::single, "float32 lighting"},
    {"double", Precision::double_, "float64 lighting, the reference"},
};
inline constexpr Choice<KernelChoice> kernel_choices[] = {
    {"auto", KernelChoice::automatic, "SIMD where the scene allows, else scalar specialised to it"},
    {"scalar", KernelChoice::scalar, "the scalar kernels, the reference"},
    {"generic", KernelChoice::generic, "one kernel reading every choice at run time"},
};
inline constexpr Choice<TransparencySort> transparency_sorts[] = {
    {"none", TransparencySort::none, "file order"},
    {"object", TransparencySort::object, "back to front by object"},
    {"triangle", TransparencySort::triangle, "back to front by triangle"},
    {"exact", TransparencySort::exact, "per sample, by depth"},
};
inline constexpr Choice<BlendMode> blend_modes[] = {
    {"over", BlendMode::over, "colour × alpha over what is behind"},
    {"premultiplied", BlendMode::premultiplied, "colour already × alpha, over what is behind"},
    {"additive", BlendMode::additive, "added to what is behind, × alpha"},
    {"multiply", BlendMode::multiply, "multiplies what is behind (a filter)"},
};
inline constexpr Choice<FogMode> fog_modes[] = {
    {"none", FogMode::none, "no fog"},
    {"linear", FogMode::linear, "linear from start to end"},
    {"exp", FogMode::exp, "exp(-density·d)"},
    {"exp2", FogMode::exp2, "exp(-(density·d)²)"},
    {"height", FogMode::height, "exponential in height"},
};
inline constexpr Choice<FogCoordinate> fog_coordinates[] = {
    {"eye_z", FogCoordinate::eye_z, "the eye-space depth, as OpenGL"},
    {"radial", FogCoordinate::radial, "the distance to the eye"},
};
inline constexpr Choice<ToneMap> tone_maps[] = {
    {"none", ToneMap::none, "none: the display transform clips at 1"},
    {"reinhard", ToneMap::reinhard, "x/(1+x)"},
    {"filmic", ToneMap::filmic, "the ACES filmic fit x(2.51x+0.03)/(x(2.43x+0.59)+0.14)"},
};
inline constexpr Choice<SceneLights> scene_light_modes[] = {
    {"auto", SceneLights::automatic, "the config's lights if it has any, else the file's"},
    {"keep", SceneLights::keep, "only the file's lights"},
    {"replace", SceneLights::replace, "only the config's lights"},
    {"add", SceneLights::add, "both"},
};

inline constexpr Choice<Projection> projections[] = {
    {"perspective", Projection::perspective, "a pinhole camera (fov_y)"},
    {"orthographic", Projection::orthographic, "parallel rays (ortho_height)"},
};
inline constexpr Choice<LightType> light_types[] = {
    {"directional", LightType::directional, "parallel light from a direction"},
    {"point", LightType::point, "light from a position, every way"},
    {"spot", LightType::spot, "light from a position, in a cone"},
};
inline constexpr Choice<Falloff> falloffs[] = {
    {"polynomial", Falloff::polynomial, "GL's 1/(constant + linear·d + quadratic·d²)"},
    {"inverse_square", Falloff::inverse_square, "physical 1/d², windowed by range as glTF recommends"},
};

// The table of each enum, found by overload.
constexpr std::span<const Choice<ShadingMode>> choices(ShadingMode) { return shading_modes; }
constexpr std::span<const Choice<SpecularModel>> choices(SpecularModel) { return specular_models; }
constexpr std::span<const Choice<FlatSource>> choices(FlatSource) { return flat_sources; }
constexpr std::span<const Choice<Brdf>> choices(Brdf) { return brdfs; }
constexpr std::span<const Choice<Precision>> choices(Precision) { return precisions; }
constexpr std::span<const Choice<KernelChoice>> choices(KernelChoice) { return kernel_choices; }
constexpr std::span<const Choice<TransparencySort>> choices(TransparencySort) { return transparency_sorts; }
constexpr std::span<const Choice<BlendMode>> choices(BlendMode) { return blend_modes; }
constexpr std::span<const Choice<FogMode>> choices(FogMode) { return fog_modes; }
constexpr std::span<const Choice<FogCoordinate>> choices(FogCoordinate) { return fog_coordinates; }
constexpr std::span<const Choice<ToneMap>> choices(ToneMap) { return tone_maps; }
constexpr std::span<const Choice<SceneLights>> choices(SceneLights) { return scene_light_modes; }
constexpr std::span<const Choice<Projection>> choices(Projection) { return projections; }
constexpr std::span<const Choice<LightType>> choices(LightType) { return light_types; }
constexpr std::span<const Choice<Falloff>> choices(Falloff) { return falloffs; }

/// The EXR compressions (OpenEXR's names; core/output/exr_file.cpp maps them).
inline constexpr Choice<const char*> exr_compressions[] = {
    {"zip", "zip", "zlib, 16 scanlines a block (the default)"},
    {"zips", "zips", "zlib, one scanline a block"},
    {"piz", "piz", "wavelet, for grainy images"},
    {"rle", "rle", "run-length"},
    {"pxr24", "pxr24", "lossy: floats to 24 bits"},
    {"b44", "b44", "lossy, fixed rate (half only)"},
    {"b44a", "b44a", "b44, flat areas smaller"},
    {"dwaa", "dwaa", "lossy DCT, 32 scanlines"},
    {"dwab", "dwab", "lossy DCT, 256 scanlines"},
    {"none", "none", "uncompressed"},
};

/// The layers an EXR can carry besides the beauty image (core/jobs/job.cpp writes them).
inline constexpr Choice<const char*> aov_names[] = {
    {"ambient", "ambient", "the ambient term"},
    {"diffuse", "diffuse", "the diffuse term"},
    {"specular", "specular", "the specular term"},
    {"emission", "emission", "the emission term"},
    {"fog", "fog", "the fog's colour added (1 - f)·fog colour"},
    {"fog_factor", "fog_factor", "f, the fraction of the surface's light that fog lets through"},
    {"alpha", "alpha", "the coverage"},
    {"depth", "depth", "eye-space distance along the view axis, +inf where no surface"},
    {"normal", "normal", "the shading normal, world space"},
};

/// Whether `text` is a name of `table`.
template <typename Table>
bool is_name(const Table& table, std::string_view text) {
    for (const auto& c : table) {
        if (c.name == text) return true;
    }
    return false;
}

template <typename Enum>
const char* name_of(Enum value) {
    for (const auto& c : choices(value)) {
        if (c.value == value) return c.name.data();
    }
    return "?";
}

template <typename Enum>
std::optional<Enum> from_name(std::string_view text) {
    for (const auto& c : choices(Enum{})) {
        if (c.name == text) return c.value;
    }
    return std::nullopt;
}

/// The names as prose: "a, b or c" (`last` "or"), or "a, b, c" (`last` ",").
template <typename Table>
std::string name_list(const Table& table, std::string_view last = "or") {
    std::string out;
    const std::size_t n = std::size(table);
    std::size_t i = 0;
    for (const auto& c : table) {
        if (i > 0 && i + 1 == n && last != ",") {
            out += ' ';
            out += last;
            out += ' ';
        } else if (i > 0) {
            out += ", ";
        }
        out += c.name;
        ++i;
    }
    return out;
}
template <typename Enum>
std::string names_of(std::string_view last = "or") {
    return name_list(choices(Enum{}), last);
}

/// The names alone, for a command line's list of choices.
template <typename Table>
std::vector<std::string> names(const Table& table) {
    std::vector<std::string> out;
    for (const auto& c : table) out.emplace_back(c.name);
    return out;
}

/// An enumerated setting's list in configs/shade-config.schema.json (a JSON pointer to
/// its "enum") with its table's names and meanings: the build writes the schema's lists
/// from these (cli/schema_sync.cpp), so a table's new row is in the schema at once.
struct SchemaEnum {
    std::string pointer;
    std::vector<std::string> names, meanings;
};
std::vector<SchemaEnum> schema_enums();
/// `schema` (the text of configs/shade-config.schema.json) with every list of
/// schema_enums() and its "enumDescriptions" written from the tables, as the file
/// holds it. Throws InputError when a pointer has no list to replace.
std::string schema_with_tables(const std::string& schema);

}  // namespace shade
