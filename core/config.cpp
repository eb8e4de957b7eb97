#include "core/config.h"
#include "core/settings.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <sstream>

#include <glob.h>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "core/error.h"

namespace shade {
namespace {

constexpr const char* stage = "config";

// ---- one tree for both formats ------------------------------------------------
// YAML and JSON are read into the same tree, each node carrying its place in the
// file (YAML line:column, or a JSON pointer), so the schema is checked once.

enum class ScalarType { plain, string, number, boolean };

struct ConfigNode {
    enum class Kind { null, scalar, sequence, map } kind = Kind::null;
    std::string text;  ///< scalars
    ScalarType scalar_type = ScalarType::plain;
    std::vector<ConfigNode> items;
    // Keys and values of a mapping side by side (a vector of pairs with the node
    // type still incomplete is not portable).
    std::vector<std::string> keys;
    std::vector<ConfigNode> values;
    std::vector<std::string> key_where;  ///< where each member's key stands
    std::string where;  ///< "file:line:col" or "file: at /json/pointer"
    std::string path;   ///< "lights[1].attenuation"
};

[[noreturn]] void fail_at(const ConfigNode& n, const std::string& what) {
    std::string message = n.where + ": ";
    if (!n.path.empty()) message += n.path + ": ";
    throw InputError(stage, message + what);
}

/// A scalar as a message may quote it: control characters shown as '?', long text cut,
/// so a binary file cannot garble the one-line error.
std::string printable(const std::string& text) {
    std::string out;
    for (unsigned char c : text) {
        if (out.size() >= 40 && (c & 0xC0) != 0x80) {  // cut only between UTF-8 characters
            out += "...";
            break;
        }
        out += (c < 0x20 || c == 0x7f) ? '?' : char(c);
    }
    return out;
}

std::string describe(const ConfigNode& n) {
    switch (n.kind) {
        case ConfigNode::Kind::null: return "nothing";
        case ConfigNode::Kind::sequence: return "a list of " + std::to_string(n.items.size());
        case ConfigNode::Kind::map: return "a mapping";
        case ConfigNode::Kind::scalar:
            return n.scalar_type == ScalarType::string ? "\"" + printable(n.text) + "\"" : printable(n.text);
    }
    return "?";
}

std::string child_path(const std::string& parent, const std::string& key) {
    return parent.empty() ? key : parent + "." + key;
}

/// Where the i-th key of a mapping stands, for a message about the key itself.
ConfigNode key_node(const ConfigNode& map, std::size_t i) {
    ConfigNode at;
    at.where = map.key_where[i];
    at.path = child_path(map.path, map.keys[i]);
    return at;
}

/// No config is nested this deep; a deeper file is hostile, and refused before the
/// recursion below could exhaust the stack.
constexpr int max_depth = 64;

ConfigNode from_yaml(const YAML::Node& y, const std::string& file, const std::string& path, int depth = 0) {
    ConfigNode n;
    n.path = path;
    const YAML::Mark mark = y.Mark();
    n.where = file + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
    if (depth > max_depth) fail_at(n, "nested deeper than " + std::to_string(max_depth) + " levels");
    switch (y.Type()) {
        case YAML::NodeType::Null:
        case YAML::NodeType::Undefined: n.kind = ConfigNode::Kind::null; break;
        case YAML::NodeType::Scalar:
            n.kind = ConfigNode::Kind::scalar;
            n.text = y.Scalar();
            n.scalar_type = y.Tag() == "!" ? ScalarType::string : ScalarType::plain;  // "!" marks a quoted scalar
            break;
        case YAML::NodeType::Sequence: {
            n.kind = ConfigNode::Kind::sequence;
            std::size_t i = 0;
            for (const YAML::Node& item : y) {
                n.items.push_back(from_yaml(item, file, path + "[" + std::to_string(i++) + "]", depth + 1));
            }
            break;
        }
        case YAML::NodeType::Map:
            n.kind = ConfigNode::Kind::map;
            for (const auto& kv : y) {
                ConfigNode key = from_yaml(kv.first, file, path, depth + 1);
                if (key.kind != ConfigNode::Kind::scalar) fail_at(key, "a mapping key must be a plain name");
                for (const std::string& existing : n.keys) {
                    if (existing == key.text) fail_at(key, "key '" + key.text + "' appears twice");
                }
                n.keys.push_back(key.text);
                n.values.push_back(from_yaml(kv.second, file, child_path(path, key.text), depth + 1));
                n.key_where.push_back(key.where);
            }
            break;
    }
    return n;
}

ConfigNode from_json(const nlohmann::json& j, const std::string& file, const std::string& pointer, const std::string& path,
                     int depth = 0) {
    ConfigNode n;
    n.path = path;
    n.where = file + ": at " + (pointer.empty() ? "/" : pointer);
    if (depth > max_depth) fail_at(n, "nested deeper than " + std::to_string(max_depth) + " levels");
    if (j.is_null()) {
        n.kind = ConfigNode::Kind::null;
    } else if (j.is_object()) {
        n.kind = ConfigNode::Kind::map;
        for (const auto& [key, value] : j.items()) {
            n.keys.push_back(key);
            n.values.push_back(from_json(value, file, pointer + "/" + key, child_path(path, key), depth + 1));
            n.key_where.push_back(n.values.back().where);
        }
    } else if (j.is_array()) {
        n.kind = ConfigNode::Kind::sequence;
        for (std::size_t i = 0; i < j.size(); ++i) {
            n.items.push_back(from_json(j[i], file, pointer + "/" + std::to_string(i), path + "[" + std::to_string(i) + "]", depth + 1));
        }
    } else {
        n.kind = ConfigNode::Kind::scalar;
        if (j.is_string()) {
            n.text = j.get<std::string>();
            n.scalar_type = ScalarType::string;
        } else if (j.is_boolean()) {
            n.text = j.get<bool>() ? "true" : "false";
            n.scalar_type = ScalarType::boolean;
        } else {
            n.text = j.dump();
            n.scalar_type = ScalarType::number;
        }
    }
    return n;
}

// ---- typed reads ----------------------------------------------------------------

double read_number(const ConfigNode& n) {
    if (n.kind == ConfigNode::Kind::scalar && (n.scalar_type == ScalarType::plain || n.scalar_type == ScalarType::number)) {
        double v = 0.0;
        const char* first = n.text.data();
        const char* last = first + n.text.size();
        auto [ptr, ec] = std::from_chars(first, last, v);
        if (ec == std::errc() && ptr == last && std::isfinite(v)) return v;
    }
    fail_at(n, "expected a finite number, got " + describe(n));
}

double read_number_in(const ConfigNode& n, double lo, double hi, const std::string& range) {
    const double v = read_number(n);
    if (v < lo || v > hi) fail_at(n, "expected a number " + range + ", got " + n.text);
    return v;
}

int read_int_in(const ConfigNode& n, int lo, int hi) {
    const double v = read_number(n);
    if (v != std::floor(v) || v < lo || v > hi) {
        fail_at(n, "expected a whole number from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got " + n.text);
    }
    return int(v);
}

bool read_bool(const ConfigNode& n) {
    if (n.kind == ConfigNode::Kind::scalar && n.scalar_type != ScalarType::string && n.scalar_type != ScalarType::number) {
        if (n.text == "true") return true;
        if (n.text == "false") return false;
    }
    fail_at(n, "expected true or false, got " + describe(n));
}

std::string read_string(const ConfigNode& n) {
    if (n.kind == ConfigNode::Kind::scalar && (n.scalar_type == ScalarType::plain || n.scalar_type == ScalarType::string)) {
        return n.text;
    }
    fail_at(n, "expected a string, got " + describe(n));
}

template <int N>
glm::vec<N, float> read_vec(const ConfigNode& n, double lo, double hi, const std::string& range) {
    if (n.kind != ConfigNode::Kind::sequence) fail_at(n, "expected a list of " + std::to_string(N) + " numbers, got " + describe(n));
    if (n.items.size() != std::size_t(N)) {
        fail_at(n, "expected a list of " + std::to_string(N) + " numbers, got " + std::to_string(n.items.size()));
    }
    glm::vec<N, float> v;
    for (int i = 0; i < N; ++i) v[i] = float(read_number_in(n.items[std::size_t(i)], lo, hi, range));
    return v;
}

constexpr double float_max = double(std::numeric_limits<float>::max());

glm::vec3 read_colour(const ConfigNode& n) { return read_vec<3>(n, 0.0, float_max, "≥ 0"); }
glm::vec3 read_point(const ConfigNode& n) { return read_vec<3>(n, -float_max, float_max, "in float range"); }
glm::vec3 read_direction(const ConfigNode& n) {
    const glm::dvec3 d(read_point(n));
    const double len = glm::length(d);  // in double: float would overflow or underflow for extreme vectors
    const glm::vec3 unit(d / len);
    if (!(len > 0.0) || !(glm::length(unit) > 0.5f)) fail_at(n, "expected a non-zero direction vector");
    return unit;
}

/// A setting with a table in core/settings.h.
template <typename Enum>
Enum read_choice(const ConfigNode& n) {
    const std::string s = read_string(n);
    if (const auto value = from_name<Enum>(s)) return *value;
    fail_at(n, "expected one of " + names_of<Enum>(",") + ", got '" + s + "'");
}

template <typename Enum>
Enum read_enum(const ConfigNode& n, std::initializer_list<std::pair<const char*, Enum>> options) {
    const std::string s = read_string(n);
    std::string names;
    for (const auto& [name, value] : options) {
        if (s == name) return value;
        names += names.empty() ? name : std::string(", ") + name;
    }
    fail_at(n, "expected one of " + names + ", got '" + s + "'");
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diag = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
            diag = up;
        }
    }
    return row[b.size()];
}

/// A mapping whose keys must all be known: an unknown key is an error that lists
/// the known ones (and the nearest, for a typo).
class Fields {
public:
    Fields(const ConfigNode& n, std::initializer_list<const char*> known) : node_(n) {
        if (n.kind != ConfigNode::Kind::map) fail_at(n, "expected a mapping, got " + describe(n));
        for (std::size_t i = 0; i < n.keys.size(); ++i) {
            const std::string& key = n.keys[i];
            bool found = false;
            for (const char* k : known) found = found || key == k;
            if (found) continue;
            std::string list, nearest;
            std::size_t best = 3;
            for (const char* k : known) {
                list += list.empty() ? k : std::string(", ") + k;
                const std::size_t d = edit_distance(key, k);
                if (d < best) best = d, nearest = k;
            }
            fail_at(key_node(n, i), "unknown key '" + key + "'" + (nearest.empty() ? "" : " (did you mean '" + nearest + "'?)") +
                            "; expected one of " + list);
        }
    }
    const ConfigNode* operator[](const char* key) const {
        for (std::size_t i = 0; i < node_.keys.size(); ++i) {
            if (node_.keys[i] == key && node_.values[i].kind != ConfigNode::Kind::null) return &node_.values[i];
        }
        return nullptr;
    }
    const ConfigNode& node() const { return node_; }

private:
    const ConfigNode& node_;
};

// ---- sections -------------------------------------------------------------------

void read_image(const ConfigNode& n, Config& c) {
    Fields f(n, {"width", "height", "background", "samples"});
    if (auto* v = f["width"]) c.width = read_int_in(*v, 1, 65536);
    if (auto* v = f["height"]) c.height = read_int_in(*v, 1, 65536);
    if (auto* v = f["background"]) c.background = read_vec<4>(*v, 0.0, float_max, "≥ 0");
    if (auto* v = f["samples"]) {
        c.samples = read_int_in(*v, 1, 256);
        if (!valid_sample_count(c.samples)) fail_at(*v, "expected a square number of samples (1, 4, 9, 16, ..., 256), got " + v->text);
    }
}

void read_camera(const ConfigNode& n, Config& c) {
    Fields f(n, {"eye", "target", "up", "fov_y", "near", "far", "projection", "ortho_height", "gltf_camera", "frame_scene"});
    CameraSettings& cam = c.camera;
    if (auto* v = f["eye"]) cam.eye = read_point(*v);
    if (auto* v = f["target"]) cam.target = read_point(*v);
    if (auto* v = f["up"]) cam.up = read_direction(*v);
    if (auto* v = f["fov_y"]) cam.fov_y_deg = float(read_number_in(*v, 1e-3, 179.0, "from 0.001 to 179 degrees"));
    if (auto* v = f["near"]) cam.znear = float(read_number_in(*v, 1e-30, float_max, "≥ 1e-30"));
    if (auto* v = f["far"]) cam.zfar = float(read_number_in(*v, 1e-30, float_max, "≥ 1e-30"));
    if (auto* v = f["projection"]) {
        cam.projection = read_enum<Projection>(*v, {{"perspective", Projection::perspective}, {"orthographic", Projection::orthographic}});
    }
    if (auto* v = f["ortho_height"]) cam.ortho_height = float(read_number_in(*v, 1e-30, float_max, "≥ 1e-30"));
    if (auto* v = f["gltf_camera"]) cam.gltf_camera = read_string(*v);
    if (auto* v = f["frame_scene"]) cam.frame_scene = read_bool(*v);
    if (cam.frame_scene && (cam.eye || cam.gltf_camera)) fail_at(n, "frame_scene: true ignores glTF cameras and needs no eye/target");
    if (cam.znear && cam.zfar && !(*cam.zfar > *cam.znear)) fail_at(*f["far"], "far must be greater than near");
    if (cam.eye.has_value() != cam.target.has_value()) {
        fail_at(n, "eye and target must be given together");
    }
    if (cam.eye && cam.target && glm::length(*cam.target - *cam.eye) == 0.0f) {
        fail_at(*f["target"], "target must differ from eye");
    }
    if (cam.gltf_camera && cam.eye) fail_at(n, "give either gltf_camera or eye/target, not both");
}

ShadingMode read_shading_mode(const ConfigNode& n) {
    return read_choice<ShadingMode>(n);
}

void read_shading(const ConfigNode& n, Config& c) {
    Fields f(n, {"mode", "specular", "local_viewer", "two_sided", "flat", "precision", "kernel"});
    if (auto* v = f["mode"]) c.shading = read_shading_mode(*v);
    if (auto* v = f["flat"]) c.flat_source = read_choice<FlatSource>(*v);
    if (auto* v = f["precision"]) c.precision = read_choice<Precision>(*v);
    if (auto* v = f["kernel"]) c.kernel = read_choice<KernelChoice>(*v);
    if (auto* v = f["specular"]) {
        c.specular = read_choice<SpecularModel>(*v);
    }
    if (auto* v = f["local_viewer"]) c.local_viewer = read_bool(*v);
    if (auto* v = f["two_sided"]) c.two_sided = read_bool(*v);
}

Light read_light(const ConfigNode& n) {
    Fields f(n, {"type", "name", "position", "direction", "ambient", "diffuse", "specular", "color", "intensity",
                 "attenuation", "falloff", "range", "spot"});
    Light l;
    const ConfigNode* type = f["type"];
    if (!type) fail_at(n, "missing key 'type' (directional, point or spot)");
    l.type = read_enum<LightType>(*type, {{"directional", LightType::directional}, {"point", LightType::point}, {"spot", LightType::spot}});
    l.name = f["name"] ? read_string(*f["name"]) : std::string(to_string(l.type)) + " light";
    if (l.positional()) {
        if (!f["position"]) fail_at(n, std::string("a ") + to_string(l.type) + " light needs 'position'");
        l.position = read_point(*f["position"]);
    } else if (f["position"]) {
        fail_at(*f["position"], "a directional light has no position (give 'direction')");
    }
    if (l.type != LightType::point) {
        if (!f["direction"]) fail_at(n, std::string("a ") + to_string(l.type) + " light needs 'direction'");
        l.direction = read_direction(*f["direction"]);
    } else if (f["direction"]) {
        fail_at(*f["direction"], "a point light has no direction");
    }

    if (f["color"] && (f["diffuse"] || f["specular"])) {
        fail_at(*f["color"], "give either 'color' or 'diffuse'/'specular', not both");
    }
    l.ambient = f["ambient"] ? read_colour(*f["ambient"]) : glm::vec3(0.0f);
    const glm::vec3 colour = f["color"] ? read_colour(*f["color"]) : glm::vec3(1.0f);
    l.diffuse = f["diffuse"] ? read_colour(*f["diffuse"]) : colour;
    l.specular = f["specular"] ? read_colour(*f["specular"]) : colour;
    if (auto* v = f["intensity"]) {
        const float k = float(read_number_in(*v, 0.0, float_max, "≥ 0"));
        l.ambient *= k;
        l.diffuse *= k;
        l.specular *= k;
    }

    if (auto* v = f["falloff"]) {
        if (!l.positional()) fail_at(*v, "a directional light has no falloff");
        l.falloff = read_enum<Falloff>(*v, {{"polynomial", Falloff::polynomial}, {"inverse_square", Falloff::inverse_square}});
    }
    if (auto* v = f["attenuation"]) {
        if (!l.positional()) fail_at(*v, "a directional light is not attenuated");
        if (l.falloff != Falloff::polynomial) fail_at(*v, "attenuation coefficients need falloff: polynomial");
        Fields a(*v, {"constant", "linear", "quadratic"});
        if (auto* x = a["constant"]) l.constant = float(read_number_in(*x, 0.0, float_max, "≥ 0"));
        // Values below float's range would silently become 0.
        if (auto* x = a["linear"]) l.linear = float(read_number_in(*x, 0.0, float_max, "≥ 0"));
        if (auto* x = a["quadratic"]) l.quadratic = float(read_number_in(*x, 0.0, float_max, "≥ 0"));
        if (l.constant + l.linear + l.quadratic == 0.0f) {  // in float: what the shader will divide by
            fail_at(*v, "the attenuation coefficients sum to zero: 1/(c + l·d + q·d²) would be infinite");
        }
    }
    if (auto* v = f["range"]) {
        if (!l.positional()) fail_at(*v, "a directional light has no range");
        if (l.falloff != Falloff::inverse_square) fail_at(*v, "range needs falloff: inverse_square");
        l.range = float(read_number_in(*v, 0.0, float_max, "≥ 0 (0: unbounded)"));
    }
    // A spot light's cut-off is 45° unless given; 180 (no cone, GL's default) must be asked for.
    if (l.type == LightType::spot) l.spot_cutoff_deg = 45.0f;
    if (auto* v = f["spot"]) {
        if (l.type != LightType::spot) fail_at(*v, "only a spot light has a spot cone");
        Fields s(*v, {"exponent", "cutoff", "inner_cone", "outer_cone"});
        const bool gl = s["exponent"] || s["cutoff"];
        const bool smooth = s["inner_cone"] || s["outer_cone"];
        if (gl && smooth) fail_at(*v, "give either exponent/cutoff (GL) or inner_cone/outer_cone (glTF), not both");
        if (smooth) {
            l.spot_shape = SpotShape::smooth_cone;
            const float inner = s["inner_cone"] ? float(read_number_in(*s["inner_cone"], 0.0, 90.0, "in [0, 90] degrees")) : 0.0f;
            const float outer = s["outer_cone"] ? float(read_number_in(*s["outer_cone"], 0.0, 90.0, "in [0, 90] degrees")) : 45.0f;
            if (!(inner < outer)) fail_at(*v, "inner_cone must be smaller than outer_cone");
            l.inner_cone = glm::radians(inner);
            l.outer_cone = glm::radians(outer);
        } else {
            l.spot_shape = SpotShape::gl_exponent;
            if (auto* x = s["exponent"]) l.spot_exponent = float(read_number_in(*x, 0.0, float_max, "≥ 0"));
            if (auto* x = s["cutoff"]) {
                const double cutoff = read_number(*x);
                if (!((cutoff >= 0.0 && cutoff <= 90.0) || cutoff == 180.0)) {
                    fail_at(*x, "expected a cut-off in [0, 90] degrees or exactly 180, got " + x->text);
                }
                l.spot_cutoff_deg = float(cutoff);
            }
        }
    }
    return l;
}

MaterialOverride read_material(const ConfigNode& n) {
    Fields f(n, {"ambient", "diffuse", "specular", "emission", "shininess", "alpha", "double_sided", "shading"});
    MaterialOverride m;
    if (auto* v = f["ambient"]) m.ambient = read_colour(*v);
    if (auto* v = f["diffuse"]) m.diffuse = read_colour(*v);
    if (auto* v = f["specular"]) m.specular = read_colour(*v);
    if (auto* v = f["emission"]) m.emission = read_colour(*v);
    if (auto* v = f["shininess"]) m.shininess = float(read_number_in(*v, 0.0, float_max, "≥ 0"));
    if (auto* v = f["alpha"]) m.alpha = float(read_number_in(*v, 0.0, 1.0, "in [0, 1]"));
    if (auto* v = f["double_sided"]) m.double_sided = read_bool(*v);
    if (auto* v = f["shading"]) m.shading = read_shading_mode(*v);
    return m;
}

void read_fog(const ConfigNode& n, Config& c) {
    Fields f(n, {"mode", "color", "density", "start", "end", "coordinate", "falloff", "base", "background"});
    FogSettings& fog = c.fog;
    fog.mode = FogMode::exp;  // GL's default mode once fog is on
    if (auto* v = f["mode"]) {
        fog.mode = read_choice<FogMode>(*v);
    }
    if (auto* v = f["color"]) fog.color = read_colour(*v);
    if (auto* v = f["density"]) fog.density = float(read_number_in(*v, 0.0, float_max, "≥ 0"));
    if (auto* v = f["start"]) fog.start = float(read_number_in(*v, -float_max, float_max, "in float range"));
    if (auto* v = f["end"]) fog.end = float(read_number_in(*v, -float_max, float_max, "in float range"));
    if (auto* v = f["coordinate"]) {
        fog.coordinate = read_choice<FogCoordinate>(*v);
        if (fog.mode == FogMode::height) fail_at(*v, "height fog integrates along the view ray: it has no coordinate choice");
    }
    if (auto* v = f["falloff"]) {
        if (fog.mode != FogMode::height) fail_at(*v, "falloff belongs to height fog (mode: height)");
        fog.falloff = float(read_number_in(*v, -float_max, float_max, "in float range"));
    }
    if (auto* v = f["base"]) {
        if (fog.mode != FogMode::height) fail_at(*v, "base belongs to height fog (mode: height)");
        fog.base = float(read_number_in(*v, -float_max, float_max, "in float range"));
    }
    if (auto* v = f["background"]) fog.background = read_bool(*v);
}

void read_output(const ConfigNode& n, Config& c) {
    Fields f(n, {"hdr", "display", "transform", "exposure", "tonemap", "half", "compression", "aovs", "bits", "dither",
                 "png_compression", "ocio_config", "ocio_source"});
    OutputSettings& o = c.output;
    if (auto* v = f["hdr"]) o.hdr = read_string(*v);
    if (auto* v = f["display"]) o.display = read_string(*v);
    if (auto* v = f["transform"]) {
        const std::string s = read_string(*v);
        if (!o.colour.transform.parse(s)) {
            fail_at(*v, "expected a display transform (none, srgb, gamma:G, gamma:A,E,G, ocio:DISPLAY/VIEW or ocio:COLORSPACE), got '" + s + "'");
        }
    }
    if (auto* v = f["exposure"]) o.colour.exposure = float(read_number_in(*v, -100.0, 100.0, "from -100 to 100 stops"));
    if (auto* v = f["tonemap"]) o.colour.tone_map = read_choice<ToneMap>(*v);
    if (auto* v = f["half"]) o.half = read_bool(*v);
    if (auto* v = f["compression"]) {
        o.compression = read_string(*v);
        if (!valid_exr_compression(o.compression)) {
            fail_at(*v, "expected an EXR compression (" + name_list(exr_compressions, ",") + "), got '" + o.compression + "'");
        }
    }
    if (auto* v = f["aovs"]) {
        if (v->kind != ConfigNode::Kind::sequence) fail_at(*v, "expected a list of AOV names, got " + describe(*v));
        for (const ConfigNode& item : v->items) {
            const std::string name = read_string(item);
            if (!valid_aov_name(name)) fail_at(item, "expected an AOV name (" + aov_name_list() + "), got '" + name + "'");
            if (std::find(o.aovs.begin(), o.aovs.end(), name) == o.aovs.end()) o.aovs.push_back(name);
        }
    }
    if (auto* v = f["bits"]) {
        o.bits = read_int_in(*v, 8, 16);
        if (o.bits != 8 && o.bits != 16) fail_at(*v, "expected 8 or 16, got " + v->text);
    }
    if (auto* v = f["dither"]) o.dither = read_bool(*v);
    if (auto* v = f["png_compression"]; v && !parse_png_compression(v->text, o.png_compression)) {
        fail_at(*v, "expected a PNG compression (fast, or a zlib level 1 to 9), got '" + v->text + "'");
    }
    if (auto* v = f["ocio_config"]) o.colour.ocio_config = read_string(*v);
    if (auto* v = f["ocio_source"]) o.colour.ocio_source = read_string(*v);
}

Config decode(const ConfigNode& root, const std::filesystem::path& name) {
    Config c;
    c.source = name;
    if (root.kind == ConfigNode::Kind::null) return c;  // an empty file is the default config
    Fields f(root, {"gl_compat", "image", "camera", "shading", "ambient", "lights", "scene_lights", "materials", "fog", "transparency",
                    "output", "threads", "memory_limit_gib", "light_scale"});
    // Read first: it changes the defaults of the settings below (GL's infinite viewer
    // and provoking-vertex flat shading), which the config may still set explicitly.
    if (auto* v = f["gl_compat"]) c.gl_compat = read_bool(*v);
    if (c.gl_compat) {
        c.local_viewer = false;
        c.flat_source = FlatSource::provoking;
    }
    if (auto* v = f["image"]) read_image(*v, c);
    if (auto* v = f["camera"]) read_camera(*v, c);
    if (auto* v = f["shading"]) read_shading(*v, c);
    if (auto* v = f["ambient"]) c.global_ambient = read_colour(*v);
    if (auto* v = f["lights"]) {
        if (v->kind != ConfigNode::Kind::sequence) fail_at(*v, "expected a list of lights, got " + describe(*v));
        for (const ConfigNode& item : v->items) c.lights.push_back(read_light(item));
    }
    if (auto* v = f["scene_lights"]) {
        c.scene_lights = read_choice<SceneLights>(*v);
        if (c.scene_lights == SceneLights::keep && !c.lights.empty()) {
            fail_at(*v, "scene_lights: keep uses only the file's lights, but the config lists lights too");
        }
    }
    if (auto* v = f["materials"]) {
        if (v->kind != ConfigNode::Kind::map) fail_at(*v, "expected a mapping from material name to overrides, got " + describe(*v));
        for (std::size_t i = 0; i < v->keys.size(); ++i) c.materials[v->keys[i]] = read_material(v->values[i]);
    }
    if (auto* v = f["fog"]) read_fog(*v, c);
    if (auto* v = f["transparency"]) {
        Fields t(*v, {"sort", "blend"});
        if (auto* x = t["sort"]) {
            c.transparency_sort = read_choice<TransparencySort>(*x);
        }
        if (auto* x = t["blend"]) {
            c.blend = read_choice<BlendMode>(*x);
        }
    }
    if (auto* v = f["output"]) read_output(*v, c);
    if (auto* v = f["threads"]) c.threads = read_int_in(*v, 0, 1024);
    if (auto* v = f["light_scale"]) c.light_scale = read_number_in(*v, 0.0, 1e12, "≥ 0");
    if (auto* v = f["memory_limit_gib"]) c.memory_limit_gib = read_number_in(*v, 0.0, 1e6, "≥ 0 (0: 3/4 of the physical memory)");
    return c;
}

nlohmann::json vec_json(const glm::vec3& v) { return {v.x, v.y, v.z}; }
nlohmann::json vec_json(const glm::vec4& v) { return {v.x, v.y, v.z, v.w}; }

nlohmann::json light_json(const Light& l) {
    nlohmann::json j = {{"type", to_string(l.type)}, {"name", l.name}, {"ambient", vec_json(l.ambient)},
                        {"diffuse", vec_json(l.diffuse)}, {"specular", vec_json(l.specular)}};
    if (l.positional()) {
        j["position"] = vec_json(l.position);
        j["falloff"] = l.falloff == Falloff::polynomial ? "polynomial" : "inverse_square";
        if (l.falloff == Falloff::polynomial) {
            j["attenuation"] = {{"constant", l.constant}, {"linear", l.linear}, {"quadratic", l.quadratic}};
        } else {
            j["range"] = l.range;
        }
    }
    if (l.type != LightType::point) j["direction"] = vec_json(l.direction);
    if (l.type == LightType::spot) {
        if (l.spot_shape == SpotShape::gl_exponent) {
            j["spot"] = {{"exponent", l.spot_exponent}, {"cutoff", l.spot_cutoff_deg}};
        } else {
            j["spot"] = {{"inner_cone", glm::degrees(l.inner_cone)}, {"outer_cone", glm::degrees(l.outer_cone)}};
        }
    }
    return j;
}

}  // namespace

nlohmann::json config_to_json(const Config& c) {
    using nlohmann::json;
    json camera = json::object();
    if (c.camera.eye) camera["eye"] = vec_json(*c.camera.eye);
    if (c.camera.target) camera["target"] = vec_json(*c.camera.target);
    if (c.camera.up) camera["up"] = vec_json(*c.camera.up);
    if (c.camera.fov_y_deg) camera["fov_y"] = *c.camera.fov_y_deg;
    if (c.camera.znear) camera["near"] = *c.camera.znear;
    if (c.camera.zfar) camera["far"] = *c.camera.zfar;
    if (c.camera.projection) camera["projection"] = *c.camera.projection == Projection::perspective ? "perspective" : "orthographic";
    if (c.camera.ortho_height) camera["ortho_height"] = *c.camera.ortho_height;
    if (c.camera.gltf_camera) camera["gltf_camera"] = *c.camera.gltf_camera;
    if (c.camera.frame_scene) camera["frame_scene"] = true;
    json lights = json::array();
    for (const Light& l : c.lights) lights.push_back(light_json(l));
    json materials = json::object();
    for (const auto& [name, m] : c.materials) {
        json o = json::object();
        if (m.ambient) o["ambient"] = vec_json(*m.ambient);
        if (m.diffuse) o["diffuse"] = vec_json(*m.diffuse);
        if (m.specular) o["specular"] = vec_json(*m.specular);
        if (m.emission) o["emission"] = vec_json(*m.emission);
        if (m.shininess) o["shininess"] = *m.shininess;
        if (m.alpha) o["alpha"] = *m.alpha;
        if (m.double_sided) o["double_sided"] = *m.double_sided;
        if (m.shading) o["shading"] = to_string(*m.shading);
        materials[name] = o;
    }
    json fog = {{"mode", to_string(c.fog.mode)}, {"color", vec_json(c.fog.color)}, {"density", c.fog.density},
                {"start", c.fog.start}, {"end", c.fog.end}, {"background", c.fog.background}};
    if (c.fog.mode == FogMode::height) {
        fog["falloff"] = c.fog.falloff;
        fog["base"] = c.fog.base;
    } else {
        fog["coordinate"] = c.fog.coordinate == FogCoordinate::eye_z ? "eye_z" : "radial";
    }
    const OutputSettings& o = c.output;
    json output = {{"transform", o.colour.transform.name()},
                   {"exposure", o.colour.exposure},
                   {"tonemap", to_string(o.colour.tone_map)},
                   {"half", o.half},
                   {"compression", o.compression},
                   {"aovs", o.aovs},
                   {"bits", o.bits},
                   {"dither", o.dithered()},
                   {"png_compression", png_compression_name(o.png_compression)},
                   {"ocio_source", o.colour.ocio_source}};
    if (o.hdr) output["hdr"] = o.hdr->string();
    if (o.display) output["display"] = o.display->string();
    if (!o.colour.ocio_config.empty()) output["ocio_config"] = o.colour.ocio_config.string();
    return {{"gl_compat", c.gl_compat},
            {"image", {{"width", c.width}, {"height", c.height}, {"background", vec_json(c.background)}, {"samples", c.samples}}},
            {"camera", camera},
            {"shading", {{"mode", to_string(c.shading)}, {"specular", to_string(c.specular)}, {"local_viewer", c.local_viewer},
                         {"two_sided", c.two_sided}, {"flat", to_string(c.flat_source)}, {"precision", to_string(c.precision)},
                         {"kernel", c.kernel == KernelChoice::generic ? "generic" : c.kernel == KernelChoice::scalar ? "scalar" : "auto"}}},
            {"ambient", vec_json(c.global_ambient)},
            {"lights", lights},
            {"scene_lights", to_string(c.scene_lights)},
            {"light_scale", c.light_scale},
            {"materials", materials},
            {"fog", fog},
            {"transparency", {{"sort", to_string(c.transparency_sort)}, {"blend", to_string(c.blend)}}},
            {"output", output},
            {"threads", c.threads},
            {"memory_limit_gib", c.memory_limit_gib}};
}

namespace {

ConfigNode parse_tree(const std::string& text, const std::filesystem::path& name) {
    const std::string file = name.string();
    const std::string ext = name.extension().string();
    ConfigNode root;
    if (ext == ".json") {
        nlohmann::json j;
        // nlohmann keeps the last of two equal keys; a config must not say a thing twice.
        std::vector<std::vector<std::string>> keys_seen;
        std::string duplicate;
        auto reject_duplicates = [&](int /*depth*/, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
            using E = nlohmann::json::parse_event_t;
            if (event == E::object_start) keys_seen.emplace_back();
            if (event == E::object_end && !keys_seen.empty()) keys_seen.pop_back();
            if (event == E::key && !keys_seen.empty() && duplicate.empty()) {
                const std::string key = parsed.get<std::string>();
                auto& seen = keys_seen.back();
                if (std::find(seen.begin(), seen.end(), key) != seen.end()) duplicate = key;
                seen.push_back(key);
            }
            return true;
        };
        try {
            j = nlohmann::json::parse(text, reject_duplicates);
        } catch (const nlohmann::json::exception& e) {
            // parse_error, and out_of_range for numbers too large to hold (found by
            // fuzz_config); nlohmann's message already says "at line L, column C".
            std::string what = e.what();
            if (auto p = what.find("] "); p != std::string::npos) what = what.substr(p + 2);
            throw InputError(stage, file + ": invalid JSON: " + what);
        }
        if (!duplicate.empty()) throw InputError(stage, file + ": key '" + duplicate + "' appears twice in one object");
        root = from_json(j, file, "", "");
    } else if (ext == ".yaml" || ext == ".yml") {
        YAML::Node y;
        try {
            y = YAML::Load(text);
        } catch (const YAML::Exception& e) {
            throw InputError(stage, file + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                                        ": invalid YAML: " + e.msg);
        }
        root = from_yaml(y, file, "");
        root.where = file;
    } else {
        throw InputError(stage, file + ": expected a .yaml, .yml or .json config file");
    }
    return root;
}

std::string read_file(const std::filesystem::path& path, const char* what) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(stage, path.string() + ": cannot open the " + what + " (no such file, or not readable)");
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

}  // namespace

Config parse_config(const std::string& text, const std::filesystem::path& name) { return decode(parse_tree(text, name), name); }

Config load_config(const std::filesystem::path& path) { return parse_config(read_file(path, "config file"), path); }

namespace {

bool is_variant_key(const std::string& key) {
    return std::find_if(std::begin(variant_keys), std::end(variant_keys), [&](const char* k) { return key == k; }) != std::end(variant_keys);
}

std::string variant_key_list() {
    std::string list;
    for (const char* k : variant_keys) list += list.empty() ? k : std::string(", ") + k;
    return list;
}

}  // namespace

VariantsFile parse_variants(const std::string& text, const std::filesystem::path& name) {
    const ConfigNode root = parse_tree(text, name);
    Fields f(root, {"variants", "baseline"});
    VariantsFile out;
    const ConfigNode* list = f["variants"];
    if (!list || list->kind != ConfigNode::Kind::sequence || list->items.empty()) {
        fail_at(list ? *list : root, "expected 'variants': a list of {name, setting: value, ...}");
    }
    for (const ConfigNode& item : list->items) {
        if (item.kind != ConfigNode::Kind::map) fail_at(item, "expected a mapping {name: ..., shading: ..., ...}, got " + describe(item));
        VariantSpec v;
        for (std::size_t i = 0; i < item.keys.size(); ++i) {
            const std::string& key = item.keys[i];
            const ConfigNode& value = item.values[i];
            if (key == "name") {
                v.name = read_string(value);
                continue;
            }
            if (!is_variant_key(key)) fail_at(key_node(item, i), "unknown key '" + key + "'; expected name or a setting: " + variant_key_list());
            if (value.kind != ConfigNode::Kind::scalar) fail_at(value, "expected a value, got " + describe(value));
            v.settings.emplace_back(key, value.text);
        }
        if (v.name.empty()) {
            for (const auto& [k, val] : v.settings) v.name += (v.name.empty() ? "" : ",") + k + "=" + val;
        }
        if (v.name.empty()) fail_at(item, "a variant needs a name or at least one setting");
        for (const VariantSpec& other : out.variants) {
            if (other.name == v.name) fail_at(item, "two variants are named '" + v.name + "'");
        }
        out.variants.push_back(std::move(v));
    }
    if (auto* b = f["baseline"]) {
        out.baseline = read_string(*b);
        bool found = false;
        for (const VariantSpec& v : out.variants) found |= v.name == out.baseline;
        if (!found) fail_at(*b, "no variant is named '" + out.baseline + "'");
    }
    return out;
}

VariantsFile load_variants(const std::filesystem::path& path) { return parse_variants(read_file(path, "variants file"), path); }

namespace {

/// A `set:` mapping of variant settings, appended to `out` (later ones win).
void read_settings(const ConfigNode& n, std::vector<std::pair<std::string, std::string>>& out) {
    if (n.kind != ConfigNode::Kind::map) fail_at(n, "expected a mapping of settings {shading: gouraud, ...}, got " + describe(n));
    for (std::size_t i = 0; i < n.keys.size(); ++i) {
        if (!is_variant_key(n.keys[i])) fail_at(key_node(n, i), "unknown setting '" + n.keys[i] + "'; expected one of " + variant_key_list());
        const ConfigNode& value = n.values[i];
        if (value.kind != ConfigNode::Kind::scalar) fail_at(value, "expected a value, got " + describe(value));
        out.emplace_back(n.keys[i], value.text);
    }
}

std::vector<std::string> read_string_list(const ConfigNode& n) {
    std::vector<std::string> out;
    if (n.kind == ConfigNode::Kind::scalar) return {read_string(n)};
    if (n.kind != ConfigNode::Kind::sequence || n.items.empty()) fail_at(n, "expected a list of paths or globs, got " + describe(n));
    for (const ConfigNode& item : n.items) out.push_back(read_string(item));
    return out;
}

/// The files a pattern names, sorted; a pattern without wildcards names itself.
/// POSIX glob(3) rather than a hand-written matcher.
std::vector<std::filesystem::path> expand_glob(const ConfigNode& at, const std::filesystem::path& base, const std::string& pattern) {
    const std::filesystem::path full = base / pattern;
    if (pattern.find_first_of("*?[") == std::string::npos) return {full.lexically_normal()};
    glob_t g{};
    const int rc = glob(full.c_str(), 0, nullptr, &g);
    std::vector<std::filesystem::path> out;
    if (rc == 0) {
        for (std::size_t i = 0; i < g.gl_pathc; ++i) out.emplace_back(std::filesystem::path(g.gl_pathv[i]).lexically_normal());
    }
    globfree(&g);
    if (out.empty()) fail_at(at, "'" + pattern + "' matches no file");
    return out;
}

}  // namespace

BatchFile parse_batch(const std::string& text, const std::filesystem::path& name) {
    const ConfigNode root = parse_tree(text, name);
    if (root.kind != ConfigNode::Kind::map) fail_at(root, "expected a mapping with 'jobs' and/or 'product'");
    Fields f(root, {"jobs", "product", "set", "output_dir"});
    const std::filesystem::path base = name.parent_path();
    std::filesystem::path output_dir = base / "out";
    if (auto* v = f["output_dir"]) output_dir = base / read_string(*v);
    std::vector<std::pair<std::string, std::string>> common;
    if (auto* v = f["set"]) read_settings(*v, common);
    if (!f["jobs"] && !f["product"]) fail_at(root, "expected 'jobs' (a list) and/or 'product' ({scenes, configs})");

    BatchFile out;
    auto path_at = [&](const ConfigNode& n) { return (base / read_string(n)).lexically_normal(); };  // relative to the file
    // A job's name unless the file gives one, and its outputs unless it names any.
    auto default_name = [](const BatchJobSpec& job) {
        return job.scene.stem().string() + (job.config ? "-" + job.config->stem().string() : std::string());
    };
    auto default_outputs = [&](BatchJobSpec& job) {
        job.hdr = (output_dir / (job.name + ".exr")).lexically_normal();
        job.display = (output_dir / (job.name + ".png")).lexically_normal();
    };
    auto add = [&](BatchJobSpec job, const ConfigNode& at) {
        for (const BatchJobSpec& other : out.jobs) {
            if (other.name == job.name) fail_at(at, "two jobs are named '" + job.name + "' (the other at " + other.where + ")");
        }
        job.where = at.where;
        out.jobs.push_back(std::move(job));
    };
    if (auto* list = f["jobs"]) {
        if (list->kind != ConfigNode::Kind::sequence) fail_at(*list, "expected a list of jobs {scene: ..., config: ...}, got " + describe(*list));
        for (const ConfigNode& item : list->items) {
            if (item.kind != ConfigNode::Kind::map) fail_at(item, "expected a job {scene: ..., config: ...}, got " + describe(item));
            Fields j(item, {"name", "scene", "config", "set", "hdr", "display"});
            BatchJobSpec job;
            const ConfigNode* scene = j["scene"];
            if (!scene) fail_at(item, "a job needs a scene");
            job.scene = path_at(*scene);
            if (auto* v = j["config"]) job.config = path_at(*v);
            job.name = j["name"] ? read_string(*j["name"]) : default_name(job);
            job.settings = common;
            if (auto* v = j["set"]) read_settings(*v, job.settings);
            const bool named = j["hdr"] || j["display"];
            if (auto* v = j["hdr"]) job.hdr = path_at(*v);
            if (auto* v = j["display"]) job.display = path_at(*v);
            if (!named) default_outputs(job);
            add(std::move(job), item);
        }
    }
    if (auto* product = f["product"]) {
        Fields p(*product, {"scenes", "configs", "set"});
        if (!p["scenes"]) fail_at(*product, "a product needs scenes: [paths or globs]");
        auto files_of = [&](const ConfigNode& list) {  // every pattern's files, in order
            std::vector<std::filesystem::path> files;
            for (const std::string& pattern : read_string_list(list)) {
                for (auto& path : expand_glob(list, base, pattern)) files.push_back(path);
            }
            return files;
        };
        const std::vector<std::filesystem::path> scenes = files_of(*p["scenes"]);
        const std::vector<std::filesystem::path> configs = p["configs"] ? files_of(*p["configs"]) : std::vector<std::filesystem::path>{};
        std::vector<std::pair<std::string, std::string>> settings = common;
        if (auto* v = p["set"]) read_settings(*v, settings);
        for (const auto& scene : scenes) {
            const std::size_t n = std::max<std::size_t>(configs.size(), 1);
            for (std::size_t c = 0; c < n; ++c) {
                BatchJobSpec job;
                job.scene = scene;
                if (!configs.empty()) job.config = configs[c];
                job.name = default_name(job);
                job.settings = settings;
                default_outputs(job);
                add(std::move(job), *product);
            }
        }
    }
    for (std::size_t i = 0; i < out.jobs.size(); ++i) {
        for (std::size_t k = 0; k < i; ++k) {
            for (const auto& a : {out.jobs[i].hdr, out.jobs[i].display}) {
                if (!a.empty() && (a == out.jobs[k].hdr || a == out.jobs[k].display)) {
                    throw InputError(stage, out.jobs[i].where + ": jobs '" + out.jobs[k].name + "' and '" + out.jobs[i].name +
                                                "' both write " + a.string());
                }
            }
        }
    }
    return out;
}

BatchFile load_batch(const std::filesystem::path& path) { return parse_batch(read_file(path, "batch file"), path); }

ShadingMode parse_shading_mode(const std::string& text) {
    if (const auto mode = from_name<ShadingMode>(text)) return *mode;
    throw InputError("arguments", "--shading: expected " + names_of<ShadingMode>() + ", got '" + text + "'");
}

SpecularModel parse_specular_model(const std::string& text) {
    if (const auto model = from_name<SpecularModel>(text)) return *model;
    throw InputError("arguments", "--specular: expected " + names_of<SpecularModel>() + ", got '" + text + "'");
}

bool valid_aov_name(const std::string& name) {
    return std::find(std::begin(aov_names), std::end(aov_names), name) != std::end(aov_names);
}

std::string aov_name_list() {
    std::string list;
    for (const char* a : aov_names) list += list.empty() ? a : std::string(", ") + a;
    return list;
}

bool parse_png_compression(const std::string& text, int& out) {
    if (text == "fast") {
        out = 0;
        return true;
    }
    if (text.size() == 1 && text[0] >= '1' && text[0] <= '9') {
        out = text[0] - '0';
        return true;
    }
    return false;
}

std::string png_compression_name(int compression) { return compression == 0 ? "fast" : std::to_string(compression); }

bool valid_exr_compression(const std::string& name) {
    for (const auto& c : exr_compressions) {
        if (name == c.name) return true;
    }
    return false;
}

bool valid_sample_count(int n) {
    for (int k = 1; k <= 16; ++k) {
        if (k * k == n) return true;
    }
    return false;
}

std::vector<std::string> apply_material_overrides(const Config& config, Scene& scene) {
    std::vector<std::string> warnings;
    for (const auto& [name, o] : config.materials) {
        bool found = false;
        for (Material& m : scene.materials) {
            if (m.name != name) continue;
            found = true;
            // A fixed parameter wins over what the glTF inputs and maps give (Material::at).
            if (o.ambient) m.ambient = *o.ambient, m.fixed.ambient = true;
            if (o.diffuse) m.diffuse = *o.diffuse, m.fixed.diffuse = true;
            if (o.specular) m.specular = *o.specular, m.fixed.specular = true;
            if (o.emission) m.emission = *o.emission, m.fixed.emission = true;
            if (o.shininess) m.shininess = *o.shininess, m.fixed.shininess = true;
            if (o.alpha) m.alpha = *o.alpha, m.fixed.alpha = true;
            if (o.double_sided) m.double_sided = *o.double_sided;
            if (o.shading) m.shading = *o.shading;
        }
        if (!found) {
            std::string names;
            for (const Material& m : scene.materials) names += (names.empty() ? "'" : ", '") + m.name + "'";
            warnings.push_back(config.source.string() + ": materials: no material named '" + name + "' in " +
                               scene.path.string() + (names.empty() ? " (it has none)" : " (it has " + names + ")"));
        }
    }
    return warnings;
}

}  // namespace shade
