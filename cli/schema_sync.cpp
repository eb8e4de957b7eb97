// Run by the build: writes the enumerated settings' lists of the config's JSON Schema
// from their tables (core/config/choices.h), touching the file only when they changed, so
// a table's new row reaches the schema editors read (configs/shade-config.schema.json)
// with no second edit. tests/config/settings_test.cpp checks the file is what this writes.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/config/choices.h"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: shade_schema_sync configs/shade-config.schema.json\n");
        return 2;
    }
    const std::filesystem::path path = argv[1];
    try {
        std::ifstream in(path, std::ios::binary);
        if (!in) throw std::runtime_error("cannot read it");
        std::ostringstream text;
        text << in.rdbuf();
        const std::string written = shade::schema_with_tables(text.str());
        if (written == text.str()) return 0;
        const std::filesystem::path temp = path.string() + ".tmp";
        std::ofstream out(temp, std::ios::binary | std::ios::trunc);
        out << written;
        out.close();
        if (!out) throw std::runtime_error("cannot write " + temp.string());
        std::filesystem::rename(temp, path);
        std::printf("schema_sync: %s: the settings' lists written from core/config/choices.h\n", path.c_str());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "schema_sync: %s: %s\n", path.c_str(), e.what());
        return 1;
    }
    return 0;
}
