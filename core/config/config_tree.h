// The config files' common ground: YAML and JSON read into one tree whose nodes
// remember their place (file:line:col, or a JSON pointer), and the typed reads and
// key checks of every schema decoder (the lighting config in core/config/config.cpp, the
// variants file in core/jobs/compare.cpp, the batch file in core/jobs/batch.cpp), so every
// error names the place and what was expected. Internal to core/.
#pragma once

#include <cstddef>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "core/util/error.h"

namespace shade::config_tree {

// YAML and JSON are read into the same tree, each node carrying its place in the
// file (YAML line:column, or a JSON pointer), so a schema is checked once.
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
    std::string where;                   ///< "file:line:col" or "file: at /json/pointer"
    std::string path;                    ///< "lights[1].attenuation"
};

/// Throws InputError("config", "<where>: <path>: <what>").
[[noreturn]] void fail_at(const ConfigNode& n, const std::string& what);

/// A key the schema does not know. Apart from other errors because a setting's key
/// can be checked alone, when its file is read, while its value may need the config
/// file it is laid over (eye needs target).
class UnknownKeyError : public InputError {
public:
    using InputError::InputError;
};

/// A scalar as a message may quote it (control characters as '?', long text cut).
std::string printable(const std::string& text);
/// A node as a message describes it: "nothing", "a list of 3", "a mapping", its text.
std::string describe(const ConfigNode& n);
std::string child_path(const std::string& parent, const std::string& key);
/// Where the i-th key of a mapping stands, for a message about the key itself.
ConfigNode key_node(const ConfigNode& map, std::size_t i);

/// YAML or JSON text (by `name`'s extension) as a tree. Throws InputError.
ConfigNode parse_tree(const std::string& text, const std::filesystem::path& name);
/// A setting's value given as YAML flow text ("[0, 1, 2]", "{type: point, ...}"), every
/// node placed at `origin` (a flag, or the place of the entry that gave the text).
ConfigNode parse_value(const std::string& text, const std::string& origin, const std::string& path);
/// A node as YAML flow text that parse_value reads back to the same node (strings the
/// file quoted stay quoted).
std::string flow_text(const ConfigNode& n);
/// Whether a setting's text is YAML flow text for parse_value (a list, a mapping, a
/// quoted string) rather than a plain scalar.
inline bool reads_as_flow(const std::string& text) {
    return !text.empty() && (text[0] == '[' || text[0] == '{' || text[0] == '"');
}
/// A node's value as a Setting holds it: a plain scalar's text, anything else as flow
/// text (a quoted scalar quoted, so "64" stays a string, as in a config file).
inline std::string value_text(const ConfigNode& n) {
    const bool plain =
        n.kind == ConfigNode::Kind::scalar && n.scalar_type != ScalarType::string && !reads_as_flow(n.text);
    return plain ? n.text : flow_text(n);
}

/// A file's text; `what` names it in the error ("config file", "batch file").
std::string read_file(const std::filesystem::path& path, const char* what);

double read_number(const ConfigNode& n);
double read_number_in(const ConfigNode& n, double lo, double hi, const std::string& range);
int read_int_in(const ConfigNode& n, int lo, int hi);
bool read_bool(const ConfigNode& n);
std::string read_string(const ConfigNode& n);

template <int N>
glm::vec<N, float> read_vec(const ConfigNode& n, double lo, double hi, const std::string& range) {
    if (n.kind != ConfigNode::Kind::sequence)
        fail_at(n, "expected a list of " + std::to_string(N) + " numbers, got " + describe(n));
    if (n.items.size() != std::size_t(N)) {
        fail_at(n, "expected a list of " + std::to_string(N) + " numbers, got " + std::to_string(n.items.size()));
    }
    glm::vec<N, float> v;
    for (int i = 0; i < N; ++i) v[i] = float(read_number_in(n.items[std::size_t(i)], lo, hi, range));
    return v;
}

inline constexpr double float_max = double(std::numeric_limits<float>::max());

glm::vec3 read_colour(const ConfigNode& n);
glm::vec3 read_point(const ConfigNode& n);
glm::vec3 read_direction(const ConfigNode& n);

std::size_t edit_distance(const std::string& a, const std::string& b);

/// The known name nearest to `key` by edit distance (at most 2 edits), or "".
std::string nearest_name(const std::string& key, std::span<const char* const> known);

/// A mapping whose keys must all be known: an unknown key is an UnknownKeyError that
/// lists the known ones (and the nearest, for a typo).
class Fields {
public:
    Fields(const ConfigNode& n, std::initializer_list<const char*> known)
        : Fields(n, std::span<const char* const>(known.begin(), known.size())) {}
    Fields(const ConfigNode& n, std::span<const char* const> known);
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

}  // namespace shade::config_tree
