// libFuzzer target: any bytes as a YAML or a JSON config (the first byte chooses).
// The parser must answer with a config or an InputError, never crash or hang.
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "core/config/config.h"
#include "core/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
    try {
        const shade::Config c = shade::parse_config(text, (data[0] & 1) ? "fuzz.json" : "fuzz.yaml");
        (void)shade::config_to_json(c);
    } catch (const shade::InputError&) {
    }
    return 0;
}
