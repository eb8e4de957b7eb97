// The command line end to end: exit codes, messages, and that a failed run
// leaves no output file behind.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <vector>

#include "core/config/choices.h"
#include "core/output/image_io.h"
#include "tests/test_util.h"

namespace shade::test {
namespace {

const std::filesystem::path box = models_dir() / "Box" / "glTF" / "Box.gltf";

struct BadConfig {
    const char* name;
    const char* file;
    const char* text;
    const char* message;  ///< the whole stderr line, after the file's folder
};

void PrintTo(const BadConfig& c, std::ostream* os) { *os << c.name; }

class BadConfigTest : public ::testing::TestWithParam<BadConfig> {};

// One case per kind of mistake: the message names the file, the place and what
// was expected; the exit code is 2; no output file appears.
TEST_P(BadConfigTest, ExitsTwoWithMessageAndWritesNothing) {
    const BadConfig& c = GetParam();
    TempDir dir;
    const std::filesystem::path config = std::string(c.text) == "<missing>" ? dir / c.file : dir.write(c.file, c.text);
    const auto r = run(shade_command("render " + quote(box) + " --config " + quote(config) + " -o " +
                                     quote(dir / "out.exr") + " --display " + quote(dir / "out.png")));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_EQ(r.output, "shade: error: config: " + config.string() + c.message + "\n");
    EXPECT_TRUE(dir.empty_except(c.file)) << "an output file was created";
}

INSTANTIATE_TEST_SUITE_P(
    Cli, BadConfigTest,
    ::testing::Values(
        BadConfig{
            "UnknownKey", "c.yaml", "shading:\n  mode: phong\n  shininess: 3\n",
            ":3:3: shading.shininess: unknown key 'shininess'; expected one of mode, brdf, specular, local_viewer, "
            "two_sided, flat, precision, kernel"},
        BadConfig{"WrongType", "c.yaml", "image: {width: 640, height: tall}\n",
                  ":1:29: image.height: expected a finite number, got tall"},
        BadConfig{"WrongArrayLength", "c.yaml", "lights:\n  - {type: directional, direction: [0, -1]}\n",
                  ":2:36: lights[0].direction: expected a list of 3 numbers, got 2"},
        BadConfig{
            "NegativeAttenuation", "c.yaml",
            "lights:\n  - type: point\n    position: [0, 2, 0]\n    attenuation: {constant: 1, quadratic: -0.1}\n",
            ":4:43: lights[0].attenuation.quadratic: expected a number ≥ 0, got -0.1"},
        BadConfig{"AttenuationSumZero", "c.yaml",
                  "lights:\n  - type: point\n    position: [0, 2, 0]\n    attenuation: {constant: 0, linear: 0, "
                  "quadratic: 0}\n",
                  ":4:18: lights[0].attenuation: the attenuation coefficients sum to zero: 1/(c + l·d + q·d²) would be "
                  "infinite"},
        BadConfig{"MissingFile", "absent.yaml", "<missing>",
                  ": cannot open the config file (no such file, or not readable)"},
        BadConfig{"UnreadableYaml", "c.yaml", "lights:\n  - {type: point, position: [0, 1, 0]\n",
                  ":3:1: invalid YAML: end of map flow not found"},
        BadConfig{"JsonWrongType", "c.json", R"({"shading": {"local_viewer": "yes"}})",
                  ": at /shading/local_viewer: shading.local_viewer: expected true or false, got \"yes\""},
        BadConfig{"UnreadableJson", "c.json", "{\"image\": {\"width\": 3,}}",
                  ": invalid JSON: parse error at line 1, column 23: syntax error while parsing object key - "
                  "unexpected '}'; expected string literal"}),
    [](const ::testing::TestParamInfo<BadConfig>& param_info) { return std::string(param_info.param.name); });

TEST(Cli, EveryCommandTakesQuietAndThenSaysNothingOnStderr) {
    // render and batch had -q; chart, convert, compare and trade take it too, and with it
    // stderr stays empty on success (stdout keeps a command's result; info writes only that).
    TempDir dir;
    const std::string exr = quote(dir / "c.exr");
    ASSERT_EQ(run(shade_command("chart -q -o " + exr + " --width 64 --height 16")).exit_code, 0);
    const std::vector<std::string> commands = {
        "chart -q -o " + quote(dir / "d.exr") + " --width 64 --height 16",
        "convert -q " + exr + " " + quote(dir / "c.png"),
        "compare -q " + quote(box) + " --width 32 --height 24 --repeats 1 --vary shading=flat,phong -o " +
            quote(dir / "cmp"),
        "trade -q --width 32 --height 24 --samples 1 --reference-samples 1 --repeats 1 -o " + quote(dir / "trade"),
        "render -q " + quote(box) + " --width 32 --height 24 -o " + quote(dir / "r.exr")};
    for (const std::string& c : commands) {
        const std::string err = (dir / "stderr.txt").string();
        // In a subshell: run() sends the outer stderr to its pipe, this one goes to the file.
        const auto r = run("(" + shade_command(c) + " 2>" + quote(err) + " >/dev/null)");
        EXPECT_EQ(r.exit_code, 0) << c << ": " << file_bytes(err);
        EXPECT_EQ(file_bytes(err), "") << c;
    }
    // -v on each: exit 0 and more said on stderr than without; with -q, refused.
    for (const std::string& c : commands) {
        const std::string verbose = std::regex_replace(c, std::regex(" -q "), " -v ");
        const std::string err = (dir / "stderr.txt").string();
        const auto r = run("(" + shade_command(verbose) + " 2>" + quote(err) + " >/dev/null)");
        EXPECT_EQ(r.exit_code, 0) << verbose << ": " << file_bytes(err);
        EXPECT_NE(file_bytes(err), "") << verbose << " said nothing more";
        EXPECT_EQ(run(shade_command(verbose + " -q")).exit_code, 2) << verbose << " -q";
    }
    EXPECT_EQ(run(shade_command("info -q " + quote(box))).output, "");  // the exit status alone
    EXPECT_NE(run(shade_command("info -v " + quote(box))).output.find("\"alpha_mode\""), std::string::npos);
    // trade writes its plot beside its tables.
    const std::string plot = file_bytes(dir / "trade" / "trade.svg");
    EXPECT_NE(plot.find("<svg"), std::string::npos);
    EXPECT_NE(plot.find("render time (ms)"), std::string::npos);
    EXPECT_TRUE(std::filesystem::exists(dir / "trade" / "trade.csv"));
}

TEST(Cli, AFailedWriteToStdoutIsOneLineAndExitOneAClosedPipeIsQuiet) {
    // Issue 34: output to a full disk was lost with exit 0.
    TempDir dir;
    std::ofstream(dir / "jobs.yaml") << "jobs:\n  - {scene: " << quote(box)
                                     << ", name: a, hdr: " << quote(dir / "a.exr")
                                     << ", set: {image.width: 16, image.height: 12}}\n";
    for (const std::string& c : {"batch -q " + quote(dir / "jobs.yaml"), "info --json " + quote(box),
                                 "render " + quote(box) + " --print-config"}) {
        const auto r = run("(" + shade_command(c) + " > /dev/full)");  // run() adds 2>&1 after
        EXPECT_EQ(r.exit_code, 1) << c << ": " << r.output;
        EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
        EXPECT_NE(r.output.find("shade: error: output: cannot write to standard output"), std::string::npos)
            << r.output;
    }
    EXPECT_TRUE(std::filesystem::exists(dir / "a.exr"));  // the job itself was done and committed
    // The reader gone (| head): quiet, status 141 as for SIGPIPE, the job committed.
    std::filesystem::remove(dir / "a.exr");
    // A pipe whose reader has already gone, so the first write fails (not a race with head).
    std::ofstream(dir / "pipe.py") << "import os, subprocess\nr, w = os.pipe()\nos.close(r)\n"
                                   << "p = subprocess.run("
                                   << nlohmann::json(shade_command("batch -q " + quote(dir / "jobs.yaml"))).dump()
                                   << ", shell=True, stdout=w, stderr=subprocess.PIPE)\n"
                                   << "print('status', p.returncode, 'stderr', repr(p.stderr))\n";
    const auto piped = run("/usr/bin/python3 " + quote(dir / "pipe.py"));
    EXPECT_NE(piped.output.find("status 141 stderr b''"), std::string::npos) << piped.output;
    EXPECT_TRUE(std::filesystem::exists(dir / "a.exr"));
}

TEST(Cli, APreviewGoesWithAnOrbit) {
    TempDir dir;
    const auto alone = run(shade_command("render " + quote(box) + " --preview " + quote(dir / "p.gif")));
    EXPECT_EQ(alone.exit_code, 2);
    EXPECT_NE(alone.output.find("--preview goes with --orbit"), std::string::npos) << alone.output;
    const auto orbit = run(shade_command("render -q " + quote(box) + " --width 32 --height 24 --orbit 3 -o " +
                                         quote(dir / "b.#.exr") + " --preview " + quote(dir / "p.gif")));
    EXPECT_EQ(orbit.exit_code, 0) << orbit.output;
    EXPECT_GT(std::filesystem::file_size(dir / "p.gif"), 100u);
}

TEST(Cli, VersionNamesTheSimdTargetAndTheLibraries) {
    // --version, -V and the `version` command alike: what a bug report needs.
    for (const char* how : {"--version", "-V", "version"}) {
        const auto r = run(shade_command(how));
        EXPECT_EQ(r.exit_code, 0) << how << ": " << r.output;
        EXPECT_EQ(r.output.rfind(std::string("shade ") + SHADE_VERSION + "\nSIMD: ", 0), 0u) << how << ": " << r.output;
        for (const char* library : {"OpenEXR ", "OpenColorIO ", "OpenImageIO ", "libpng ", "libdeflate ", "Highway "})
            EXPECT_NE(r.output.find(library), std::string::npos) << how << ": " << library;
        EXPECT_EQ(r.output.find("\n\n"), std::string::npos) << how << ": no blank line";
    }
}

TEST(Cli, AnOrbitOfEXRsAloneSaysHowToHaveItsPictures) {
    TempDir dir;
    const std::string orbit =
        "render " + quote(box) + " --orbit 2 --width 16 --height 12 -o " + quote(dir / "x.##.exr");
    const auto exr_only = run(shade_command(orbit));
    EXPECT_EQ(exr_only.exit_code, 0) << exr_only.output;
    EXPECT_NE(exr_only.output.find("shade: note: EXR frames only; --display PATTERN"), std::string::npos)
        << exr_only.output;
    const auto both = run(shade_command(orbit + " --display " + quote(dir / "x.##.png")));
    EXPECT_EQ(both.exit_code, 0) << both.output;
    EXPECT_EQ(both.output.find("EXR frames only"), std::string::npos) << both.output;
    EXPECT_TRUE(std::filesystem::exists(dir / "x.01.png"));
}

TEST(Cli, BadArgumentExitsTwo) {
    TempDir dir;
    const auto r = run(shade_command("render " + quote(box) + " --shading smooth -o " + quote(dir / "a.exr")));
    EXPECT_EQ(r.exit_code, 2);
    // A flag is read by the config's own decoder: the message names the flag, the key
    // and the valid values, as a config file's would name its line.
    EXPECT_EQ(r.output,
              "shade: error: config: --shading: shading.mode: expected one of flat, gouraud, phong, got 'smooth'\n");
    EXPECT_TRUE(dir.empty_except(""));
}

TEST(Cli, UnknownFlagExitsTwo) {
    const auto r = run(shade_command("render " + quote(box) + " --bogus"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("--bogus"), std::string::npos);
}

TEST(Cli, ArgumentParserErrorsAreOneLineInTheCommonFormat) {
    const std::pair<std::string, std::string> cases[] = {
        {"render " + quote(box) + " --width 3000000000",
         "--width: cannot read '3000000000' (not a number, or out of range) (see --help)"},
        {"render " + quote(box) + " --samples abc",
         "--samples: cannot read 'abc' (not a number, or out of range) (see --help)"},
        {"render " + quote(box) + " --bogus", "The following argument was not expected: --bogus (see --help)"},
        {"render", "scene is required (see --help)"},
        {"", "A subcommand is required (see --help)"},
    };
    for (const auto& [args, message] : cases) {
        const auto r = run(shade_command(args));
        EXPECT_EQ(r.exit_code, 2) << args;
        EXPECT_EQ(r.output, "shade: error: arguments: " + message + "\n") << args;
    }
}

TEST(Cli, AJpegWiderThanItsFormatIsRefusedBeforeRendering) {
    // libjpeg would print its own message and end the process.
    TempDir dir;
    const auto r =
        run(shade_command("render " + quote(box) + " --width 65536 --height 4 --display " + quote(dir / "w.jpg")));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.output, "shade: error: arguments: " + (dir / "w.jpg").string() +
                            ": JPEG holds at most 65500 pixels on a side, not 65536×4; use .png or .tif\n");
    EXPECT_TRUE(dir.empty_except(""));
}

TEST(Cli, MissingSceneExitsTwo) {
    TempDir dir;
    const auto r = run(shade_command("render " + quote(dir / "nope.gltf") + " -o " + quote(dir / "a.exr")));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.output, "shade: error: scene: " + (dir / "nope.gltf").string() + ": no such file\n");
    EXPECT_TRUE(dir.empty_except(""));
}

TEST(Cli, HelpExitsZero) {
    const auto r = run(shade_command("render --help"));
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_NE(r.output.find("--config"), std::string::npos);
    EXPECT_NE(r.output.find("--stats"), std::string::npos);
}

TEST(Cli, RenderWritesBothOutputsAndStatsJson) {
    TempDir dir;
    const auto r = run(shade_command("render " + quote(box) + " --width 64 --height 48 --stats json -o " +
                                     quote(dir / "a.exr") + " --display " + quote(dir / "a.png")));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(std::filesystem::exists(dir / "a.exr"));
    EXPECT_TRUE(std::filesystem::exists(dir / "a.png"));
    EXPECT_NE(r.output.find("\"kernel\""), std::string::npos);
    EXPECT_NE(r.output.find("\"features\""), std::string::npos);
    // Only the two outputs: no temporary file left behind.
    int files = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++files;
    EXPECT_EQ(files, 2);
}

TEST(Cli, ConvertReproducesTheRendersDisplayImage) {
    TempDir dir;
    const auto r = run(shade_command("render " + quote(box) + " --width 64 --height 48 -q --transform gamma:2.4 -o " +
                                     quote(dir / "a.exr") + " --display " + quote(dir / "a.png")));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto c =
        run(shade_command("convert " + quote(dir / "a.exr") + " " + quote(dir / "b.png") + " --transform gamma:2.4"));
    ASSERT_EQ(c.exit_code, 0) << c.output;
    // The same codes (render's file also records the inputs hash, which convert's cannot know).
    const DisplayFile a = read_display(dir / "a.png"), b = read_display(dir / "b.png");
    EXPECT_EQ(a.codes, b.codes) << "convert gave different codes from render's own display image";
    EXPECT_EQ(a.colorspace, b.colorspace);
    // As the README says: the same bytes but for the render's two tEXt chunks that
    // --resume reads (shade:inputs, shade:inputs_hash).
    const std::string render_png = file_bytes(dir / "a.png"), convert_png = file_bytes(dir / "b.png");
    std::string without_inputs = render_png.substr(0, 8);
    int dropped = 0;
    for (std::size_t at = 8; at + 12 <= render_png.size();) {
        const auto byte = [&](std::size_t i) { return std::uint32_t(std::uint8_t(render_png[i])); };
        const std::size_t length = (byte(at) << 24) | (byte(at + 1) << 16) | (byte(at + 2) << 8) | byte(at + 3);
        const std::string chunk = render_png.substr(at, length + 12);
        const bool inputs = chunk.compare(4, 4, "tEXt") == 0 && chunk.compare(8, 12, "shade:inputs") == 0;
        if (inputs)
            ++dropped;
        else
            without_inputs += chunk;
        at += length + 12;
    }
    EXPECT_EQ(dropped, 2);
    EXPECT_TRUE(without_inputs == convert_png) << "convert's PNG differs from the render's in more than its inputs";
}

TEST(Cli, ConvertWithABadTransformExitsTwoAndWritesNothing) {
    TempDir dir;
    const auto r = run(
        shade_command("convert " + quote(dir / "a.exr") + " " + quote(dir / "b.png") + " --transform ocio:sRGB/Nope"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("display 'sRGB' has no view 'Nope'"), std::string::npos) << r.output;
    EXPECT_TRUE(dir.empty_except(""));
}

TEST(Cli, NoOutputMayBeAnInputOfTheSameRun) {
    TempDir dir;
    const std::filesystem::path folder = dir / "scene";
    std::filesystem::copy(models_dir() / "BoxTextured" / "glTF", folder);
    const std::string texture_before = file_bytes(folder / "CesiumLogoFlat.png");
    const std::string scene = quote(folder / "BoxTextured.gltf");
    std::filesystem::copy_file(source_dir() / "examples" / "environments" / "studio.exr", dir / "studio.exr");
    for (const std::string& outputs : {" --display " + quote(folder / "CesiumLogoFlat.png"),  // a texture it reads
                                       " -o " + quote(dir / "studio.exr")}) {                 // the environment map
        const auto r = run(shade_command("render " + scene + outputs +
                                         " --width 32 --height 24 --set environment.map=" + quote(dir / "studio.exr")));
        EXPECT_EQ(r.exit_code, 2) << outputs << ": " << r.output;
        EXPECT_NE(r.output.find("would overwrite an input of the render"), std::string::npos) << r.output;
    }
    EXPECT_EQ(file_bytes(folder / "CesiumLogoFlat.png"), texture_before);
    // convert's input is not its output.
    ASSERT_EQ(
        run(shade_command("render " + quote(box) + " --display " + quote(dir / "x.png") + " --width 32 --height 24"))
            .exit_code,
        0);
    const std::string png_before = file_bytes(dir / "x.png");
    const auto same = run(shade_command("convert " + quote(dir / "x.png") + " " + quote(dir / "x.png")));
    EXPECT_EQ(same.exit_code, 2) << same.output;
    EXPECT_NE(same.output.find("the output is the input"), std::string::npos) << same.output;
    EXPECT_EQ(file_bytes(dir / "x.png"), png_before);
}

TEST(Cli, AnEmptyOutputNameAndAGammaNoFileCanRecordAreRefusedBeforeRendering) {
    TempDir dir;
    for (const std::string flags : {" -o ''", " --display ''", " --set output.hdr=''", " --transform gamma:1e-6"}) {
        const auto r = run("cd " + quote(dir.path()) + " && " +
                           shade_command("render " + quote(box) + flags + " --width 32 --height 24"));
        EXPECT_EQ(r.exit_code, 2) << flags << ": " << r.output;
        EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
        EXPECT_TRUE(dir.empty_except("")) << flags << " wrote something";  // not out/Box.exr
    }
}

TEST(Cli, ChartWritesLinearAndDisplayCharts) {
    TempDir dir;
    const auto r = run(shade_command("chart -o " + quote(dir / "c.exr") + " --display " + quote(dir / "c.png") +
                                     " --width 110 --height 40"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(std::filesystem::exists(dir / "c.exr"));
    EXPECT_TRUE(std::filesystem::exists(dir / "c.png"));
}

TEST(Cli, InfoJsonReportsCounts) {
    const auto r = run(shade_command("info --json " + quote(box)));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("\"triangles\": 12"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace shade::test

namespace shade {
namespace {

TEST(Cli, TheExecutableLinksNoOpenImageIOAndLoadsItsModuleOnlyWhenAsked) {
    // OpenImageIO's ~260 libraries cost every run ~0.3 s in the dynamic loader: it
    // lives in libshade_oiio.so, opened for TIFF, JPEG and other formats only.
    const auto ldd = test::run("ldd " + test::quote(test::executable_dir() / "shade"));
    ASSERT_EQ(ldd.exit_code, 0) << ldd.output;
    EXPECT_EQ(ldd.output.find("libOpenImageIO"), std::string::npos) << ldd.output;
    EXPECT_TRUE(std::filesystem::exists(test::executable_dir() / "libshade_oiio.so"));
    test::TempDir dir;
    const std::string box = test::quote(test::models_dir() / "Box" / "glTF" / "Box.gltf");
    // LD_DEBUG=files lists every object the loader opens, dlopen's among them.
    auto opened = [&](const std::string& outputs) {
        return test::run("LD_DEBUG=files " +
                         test::shade_command("render -q " + box + " --width 16 --height 16 " + outputs) + " 2>&1");
    };
    const auto exr_png = opened("-o " + test::quote(dir / "a.exr") + " --display " + test::quote(dir / "a.png"));
    EXPECT_EQ(exr_png.output.find("libshade_oiio.so"), std::string::npos) << "an EXR and a PNG loaded OpenImageIO";
    const auto tiff = opened("--display " + test::quote(dir / "a.tif"));
    EXPECT_NE(tiff.output.find("libshade_oiio.so"), std::string::npos);
    EXPECT_TRUE(image_reads_whole(dir / "a.tif"));
}

}  // namespace
}  // namespace shade

namespace shade {
namespace {

/// The README's usage block (the first ```sh block after "## Use"), a line per command
/// (continuation lines joined), and the paragraph after it.
std::map<std::string, std::string> readme_usage(std::string& after) {
    std::ifstream in(test::source_dir() / "README.md");
    std::stringstream all;
    all << in.rdbuf();
    const std::string text = all.str();
    const std::size_t use = text.find("## Use");
    const std::size_t start = text.find("```sh\n", use) + 6, end = text.find("```", start);
    std::map<std::string, std::string> usage;
    std::string current;
    std::istringstream lines(text.substr(start, end - start));
    for (std::string line; std::getline(lines, line);) {
        if (line.rfind("shade ", 0) == 0) current = line.substr(6, line.find(' ', 6) - 6);
        usage[current] += " " + line;
    }
    after = text.substr(end, text.find("\n\n", end) - end);
    return usage;
}

std::set<std::string> flags_in(const std::string& text) {
    std::set<std::string> out;
    const std::regex flag(R"((^|[\s\[|(`,/])(--?[a-z][a-z-]*))");
    for (auto m = std::sregex_iterator(text.begin(), text.end(), flag); m != std::sregex_iterator(); ++m)
        out.insert((*m)[2]);
    return out;
}

TEST(Cli, TheReadmesUsageNamesEveryFlagThereIsAndOnlyThose) {
    std::string after;
    const auto usage = readme_usage(after);
    for (const char* command : {"render", "info", "convert", "chart", "compare", "trade", "batch"}) {
        ASSERT_TRUE(usage.count(command)) << command << " is not in the README's usage block";
        const auto help = test::run(test::shade_command(std::string(command) + " --help"));
        ASSERT_EQ(help.exit_code, 0);
        std::set<std::string> documented = flags_in(usage.at(command));
        if (std::string(command) == "render") {
            for (const std::string& f : flags_in(after)) documented.insert(f);
        }
        // Each option of the help, with its aliases ("-c,--config"): the names before its description.
        std::vector<std::set<std::string>> options;
        std::set<std::string> real;
        std::istringstream lines(help.output);
        for (std::string line; std::getline(lines, line);) {
            const std::size_t begin = line.find_first_not_of(' ');
            if (begin == std::string::npos || line[begin] != '-') continue;
            const std::set<std::string> names = flags_in(line.substr(0, line.find("  ", begin)));
            options.push_back(names);
            real.insert(names.begin(), names.end());
        }
        for (const std::string& f : documented)
            EXPECT_TRUE(real.count(f)) << "README: shade " << command << " " << f << " does not exist";
        if (std::string(command) == "render" || std::string(command) == "batch" || std::string(command) == "info") {
            for (const std::set<std::string>& names : options) {
                if (names.count("--help")) continue;
                bool named = false;
                for (const std::string& n : names) named |= documented.count(n) > 0;
                EXPECT_TRUE(named) << "shade " << command << " " << *names.rbegin()
                                   << " is missing from the README's usage";
            }
        }
    }
    // Where the usage shows a setting's choices, they are its table's names.
    const std::string& render = usage.at("render");
    auto shown = [&](const std::string& flag) {
        const std::regex choices(flag + R"( ([a-z-]+(?:\|[a-z-]+)+))");
        std::smatch m;
        EXPECT_TRUE(std::regex_search(render, m, choices)) << flag;
        std::set<std::string> out;
        std::istringstream names(m[1].str());
        for (std::string n; std::getline(names, n, '|');) out.insert(n);
        return out;
    };
    auto table = [](const auto& t) {
        const std::vector<std::string> n = names(t);
        return std::set<std::string>(n.begin(), n.end());
    };
    EXPECT_EQ(shown("--shading"), table(shading_modes));
    EXPECT_EQ(shown("--specular"), table(specular_models));
    EXPECT_EQ(shown("--precision"), table(precisions));
    EXPECT_EQ(shown("--kernel"), table(kernel_choices));
    EXPECT_EQ(shown("--sort"), table(transparency_sorts));
    EXPECT_EQ(shown("--blend"), table(blend_modes));
}

}  // namespace
}  // namespace shade
