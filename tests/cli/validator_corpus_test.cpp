// The glTF-Validator corpus (tests/validator/, KhronosGroup/glTF-Validator's test files):
// every file renders (exit 0, nothing but warnings) or is refused (exit 2, one error
// line naming it, no output), never a crash, a sanitizer report or another code; each
// as tests/validator/verdicts.tsv records (scripts/fixtures/validator_corpus.py), and
// docs/validator.md's table of the validator's errors counts what that file says.
#include <gtest/gtest.h>
#include <map>
#include <sstream>

#include "tests/test_util.h"

namespace shade::test {
namespace {

struct Verdict {
    std::string file, validator_errors, shade;  ///< shade: refused, warned or rendered
};

void PrintTo(const Verdict& v, std::ostream* os) { *os << v.file; }

std::vector<Verdict> verdicts() {
    std::vector<Verdict> out;
    std::istringstream in(file_bytes(source_dir() / "tests" / "validator" / "verdicts.tsv"));
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream fields(line);
        Verdict v;
        std::string warnings;
        std::getline(fields, v.file, '\t');
        std::getline(fields, v.validator_errors, '\t');
        std::getline(fields, warnings, '\t');
        std::getline(fields, v.shade, '\t');
        out.push_back(v);
    }
    return out;
}

std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
}

class ValidatorCorpus : public ::testing::TestWithParam<Verdict> {};

TEST_P(ValidatorCorpus, RendersOrIsRefusedInOneLineAsRecorded) {
    const Verdict& v = GetParam();
    const std::filesystem::path input = source_dir() / "tests" / "validator" / v.file;
    TempDir dir;
    const auto r = run(shade_command("render " + quote(input) + " -o " + quote(dir / "x.exr") + " --display " +
                                     quote(dir / "x.png") + " --width 64 --height 48"));
    const std::vector<std::string> lines = lines_of(r.output);
    ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 2) << "exit " << r.exit_code << ": " << r.output;
    if (r.exit_code == 2) {
        ASSERT_EQ(lines.size(), 1u) << r.output;
        EXPECT_EQ(lines[0].rfind("shade: error: ", 0), 0u) << r.output;
        EXPECT_NE(lines[0].find(input.string()), std::string::npos) << "names the file: " << r.output;
        EXPECT_TRUE(dir.empty_except(""));
    } else {
        for (const std::string& line : lines) EXPECT_EQ(line.rfind("shade: warning: ", 0), 0u) << r.output;
        EXPECT_TRUE(std::filesystem::exists(dir / "x.exr") && std::filesystem::exists(dir / "x.png"));
    }
    const std::string outcome = r.exit_code == 2 ? "refused" : lines.empty() ? "rendered" : "warned";
    EXPECT_EQ(outcome, v.shade) << "the validator's errors: " << v.validator_errors << "\n" << r.output;
    // info reads the same file without a camera or a render: the same answer or a kinder one.
    const auto info = run("(" + shade_command("info " + quote(input)) + " 2>&1 > /dev/null)");  // its messages
    EXPECT_TRUE(info.exit_code == 0 || info.exit_code == 2) << info.output;
    if (info.exit_code == 2) {
        EXPECT_EQ(lines_of(info.output).size(), 1u) << info.output;
    }
}

std::string test_name(const ::testing::TestParamInfo<Verdict>& info) {
    std::string name = info.param.file;
    for (char& c : name)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    return name;
}

INSTANTIATE_TEST_SUITE_P(Validator, ValidatorCorpus, ::testing::ValuesIn(verdicts()), test_name);

TEST(ValidatorCorpusTable, CountsWhatTheVerdictsSayForEveryErrorWithAReason) {
    std::map<std::string, std::map<std::string, int>> counted;  // code → outcome → files
    for (const Verdict& v : verdicts()) {
        if (v.validator_errors == "-") ++counted["(valid)"][v.shade];
        std::istringstream codes(v.validator_errors);
        for (std::string code; v.validator_errors != "-" && std::getline(codes, code, ',');) ++counted[code][v.shade];
    }
    std::map<std::string, std::string> rows;  // code → "files refused warned rendered"
    for (const std::string& line : lines_of(file_bytes(source_dir() / "docs" / "validator.md"))) {
        if (line.rfind("| `", 0) != 0 && line.rfind("| (valid)", 0) != 0) continue;
        std::vector<std::string> cells;
        std::istringstream in(line.substr(1));
        for (std::string cell; std::getline(in, cell, '|');) {
            cell.erase(0, cell.find_first_not_of(" `"));
            cell.erase(cell.find_last_not_of(" `") + 1);
            cells.push_back(cell);
        }
        ASSERT_EQ(cells.size(), 6u) << line;
        EXPECT_TRUE(cells[5].size() > 10 && cells[5] != "TODO") << "a reason for " << cells[0];
        rows[cells[0]] = cells[1] + " " + cells[2] + " " + cells[3] + " " + cells[4];
    }
    ASSERT_EQ(rows.size(), counted.size()) << "one row for each of the validator's errors in the corpus";
    for (auto& [code, outcomes] : counted) {
        const int total = outcomes["refused"] + outcomes["warned"] + outcomes["rendered"];
        EXPECT_EQ(rows[code], std::to_string(total) + " " + std::to_string(outcomes["refused"]) + " " +
                                  std::to_string(outcomes["warned"]) + " " + std::to_string(outcomes["rendered"]))
            << code;
    }
}

}  // namespace
}  // namespace shade::test
