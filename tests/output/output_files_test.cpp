// Outputs appear whole or not at all: checked writes, the all-or-nothing commit,
// stale temporaries, signals, and every command on a full disk. A full disk is a
// file-size limit (prlimit --fsize): shade ignores SIGXFSZ, so write() fails with
// EFBIG exactly where ENOSPC would, without root or a real full filesystem.
#include "core/output/output_files.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/util/error.h"
#include "tests/test_util.h"

extern char** environ;

namespace shade {
namespace {

using namespace shade::test;

/// The temporary files in `dir` (shade's are hidden and contain ".tmp").
std::vector<std::string> temporaries_in(const std::filesystem::path& dir) {
    std::vector<std::string> found;
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
        const std::string name = e.path().filename().string();
        if (name.size() > 1 && name[0] == '.' && name.find(".tmp") != std::string::npos) found.push_back(name);
    }
    return found;
}

TEST(PendingFile, NothingAppearsUntilCommitAndTheTemporaryGoesWithTheObject) {
    TempDir dir;
    {
        PendingFile f(dir / "sub" / "a.txt", "hello");
        EXPECT_FALSE(std::filesystem::exists(dir / "sub" / "a.txt"));
        EXPECT_EQ(file_bytes(f.temp_path()), "hello");
    }
    EXPECT_TRUE(temporaries_in(dir.path()).empty());
    commit(PendingFile(dir / "sub" / "a.txt", "hello"));
    EXPECT_EQ(file_bytes(dir / "sub" / "a.txt"), "hello");
    EXPECT_TRUE(temporaries_in(dir.path()).empty());
}

TEST(PendingFile, AFolderInTheWayFailsBeforeAnyRename) {
    TempDir dir;
    dir.write("a.png", "earlier a");
    std::filesystem::create_directories(dir / "b.png");
    std::vector<PendingFile> files;
    files.emplace_back(dir / "a.png", "new a");
    files.emplace_back(dir / "b.png", "new b");
    try {
        commit_all(files);
        ADD_FAILURE() << "committed over a folder";
    } catch (const RuntimeFailure& e) {
        EXPECT_EQ(std::string(e.what()), (dir / "b.png").string() + ": is a folder");
    }
    files.clear();
    EXPECT_EQ(file_bytes(dir / "a.png"), "earlier a");
    EXPECT_TRUE(temporaries_in(dir.path()).empty());
}

TEST(PendingFile, ARenameThatFailsPartWayPutsTheEarlierOutputsBack) {
    TempDir dir;
    dir.write("a.exr", "earlier a");
    dir.write("b.png", "earlier b");
    std::vector<PendingFile> files;
    files.emplace_back(dir / "a.exr", "new a");
    files.emplace_back(dir / "new.tif", "new c");  // no earlier file: removed again
    files.emplace_back(dir / "b.png", "new b");
    // The third rename fails after two succeeded: its temporary file is gone.
    std::filesystem::remove(files[2].temp_path());
    EXPECT_THROW(commit_all(files), RuntimeFailure);
    files.clear();
    EXPECT_EQ(file_bytes(dir / "a.exr"), "earlier a");
    EXPECT_EQ(file_bytes(dir / "b.png"), "earlier b");
    EXPECT_FALSE(std::filesystem::exists(dir / "new.tif"));
    EXPECT_TRUE(temporaries_in(dir.path()).empty());
}

/// The pid of a process that has just ended.
pid_t dead_pid() {
    const pid_t child = fork();
    if (child == 0) _exit(0);
    waitpid(child, nullptr, 0);
    return child;
}

TEST(PendingFile, ACommitRemovesTheTemporariesOfRunsThatAreGone) {
    TempDir dir;
    char host[256] = {};
    gethostname(host, sizeof host - 1);
    const std::string mine_dead = ".img.exr.tmp-" + std::string(host) + "-" + std::to_string(dead_pid()) + "-3.exr";
    const std::string mine_live = ".img.exr.tmp-" + std::string(host) + "-" + std::to_string(getppid()) + "-0.exr";
    const std::string other_host = ".img.exr.tmp-elsewhere-12-0.exr";
    const std::string legacy = ".img.exr.tmp123456.exr";
    const std::string other_output =
        ".other.exr.tmp-" + std::string(host) + "-" + std::to_string(dead_pid()) + "-0.exr";
    for (const std::string& name : {mine_dead, mine_live, other_host, legacy, other_output}) dir.write(name, "partial");
    // Killed more than an hour ago (an old version's name), and a day ago on another host.
    const auto old = std::filesystem::file_time_type::clock::now() - std::chrono::hours(25);
    std::filesystem::last_write_time(dir / legacy, old);
    commit(PendingFile(dir / "img.exr", "whole"));
    std::set<std::string> left;
    for (const std::string& t : temporaries_in(dir.path())) left.insert(t);
    EXPECT_EQ(left, (std::set<std::string>{mine_live, other_host, other_output}));
    std::filesystem::last_write_time(dir / other_host, old);
    EXPECT_EQ(remove_stale_temporaries(dir / "img.exr"), 1u);
}

TEST(LineFile, HoldsWholeLinesAndReportsAFailedWrite) {
    TempDir dir;
    {
        LineFile log(dir / "log.jsonl");
        EXPECT_FALSE(log.append("{\"a\": 1}"));
        EXPECT_FALSE(log.append("{\"b\": 2}"));
        EXPECT_FALSE(log.close());
    }
    EXPECT_EQ(file_bytes(dir / "log.jsonl"), "{\"a\": 1}\n{\"b\": 2}\n");
    LineFile full("/dev/full");
    const auto failure = full.append("x");
    ASSERT_TRUE(failure);
    EXPECT_EQ(*failure, "/dev/full: cannot write: No space left on device");
}

// --- every command on a full disk -------------------------------------------------

/// `command` with files limited to `bytes` bytes.
CommandResult run_limited(std::size_t bytes, const std::string& command) {
    return run("prlimit --fsize=" + std::to_string(bytes) + " " + command);
}

std::string duck() { return quote(models_dir() / "Duck" / "glTF-Binary" / "Duck.glb"); }

struct FullDiskCase {
    std::string command;  ///< shade's arguments; {dir} is the output folder
    std::string failing;  ///< the output that does not fit
    std::vector<std::string> outputs;
    std::size_t limit = 4096;  ///< bytes a file may have
};

class FullDisk : public ::testing::TestWithParam<FullDiskCase> {};

std::string expand(std::string text, const std::filesystem::path& dir) {
    for (std::size_t at; (at = text.find("{dir}")) != std::string::npos;) text.replace(at, 5, dir.string());
    return text;
}

TEST_P(FullDisk, TheWriteFailsWithOneLineAndEarlierFilesStayAsTheyWere) {
    const FullDiskCase& c = GetParam();
    TempDir dir;
    if (c.command.rfind("convert", 0) == 0) {
        ASSERT_EQ(run(shade_command("render -q " + duck() + " --width 256 --height 256 -o " + quote(dir / "in.exr")))
                      .exit_code,
                  0);
    }
    for (const std::string& name : c.outputs) dir.write(name, "earlier " + name);
    const CommandResult r = run_limited(c.limit, shade_command(expand(c.command, dir.path())));
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_EQ(r.output, "shade: error: output: " + (dir / c.failing).string() + ": cannot write: File too large\n");
    for (const std::string& name : c.outputs)
        EXPECT_TRUE(file_bytes(dir / name) == "earlier " + name) << name << " changed";
    EXPECT_TRUE(temporaries_in(dir.path()).empty());
}

INSTANTIATE_TEST_SUITE_P(
    Commands, FullDisk,
    ::testing::Values(
        FullDiskCase{"render -q " + duck() + " --width 256 --height 256 -o {dir}/a.exr", "a.exr", {"a.exr"}},
        FullDiskCase{"render -q " + duck() + " --width 256 --height 256 --display {dir}/a.png", "a.png", {"a.png"}},
        FullDiskCase{"render -q " + duck() + " --width 256 --height 256 --display {dir}/a.tif", "a.tif", {"a.tif"}},
        FullDiskCase{"render -q " + duck() + " --width 256 --height 256 --display {dir}/a.jpg", "a.jpg", {"a.jpg"}},
        // The EXR (49 kB) fits; the PNG after it (63 kB) does not: neither earlier file changes.
        FullDiskCase{"render -q " + duck() + " --width 256 --height 256 -o {dir}/a.exr --display {dir}/a.png",
                     "a.png",
                     {"a.exr", "a.png"},
                     55000},
        FullDiskCase{"convert {dir}/in.exr {dir}/c.png --transform gamma:2.2", "c.png", {"c.png"}},
        FullDiskCase{"convert {dir}/in.exr {dir}/c.jpg", "c.jpg", {"c.jpg"}},
        FullDiskCase{"convert {dir}/in.exr {dir}/c.tif --bits 16", "c.tif", {"c.tif"}},
        FullDiskCase{"chart --display {dir}/chart.tif", "chart.tif", {"chart.tif"}},
        FullDiskCase{"chart --display {dir}/chart.jpg", "chart.jpg", {"chart.jpg"}},
        FullDiskCase{"chart -o {dir}/chart.exr", "chart.exr", {"chart.exr"}},
        FullDiskCase{
            "chart -o {dir}/chart.exr --display {dir}/chart.png", "chart.png", {"chart.exr", "chart.png"}, 100000}));

TEST(FullDiskBatch, TheJobThatDoesNotFitFailsTheRestRunAndTheLogIsValid) {
    TempDir dir;
    dir.write("big.yaml", "image: {width: 256, height: 256}\n");
    dir.write("tiny.yaml", "image: {width: 8, height: 8}\n");
    const std::string scene = ", scene: " + duck() + ", ";
    dir.write("jobs.yaml",
              "jobs:\n"
              "  - {name: big" +
                  scene +
                  "config: big.yaml, display: big.png}\n"
                  "  - {name: tiny" +
                  scene +
                  "config: tiny.yaml, display: tiny.png}\n"
                  "  - {name: jpeg" +
                  scene +
                  "config: big.yaml, display: big.jpg}\n"
                  "  - {name: exr" +
                  scene +
                  "config: big.yaml, hdr: big.exr}\n"
                  "  - {name: tiff" +
                  scene + "config: big.yaml, display: big.tif}\n");
    const CommandResult r = run_limited(
        4096, shade_command("batch -q --jobs 1 " + quote(dir / "jobs.yaml") + " --log " + quote(dir / "log.jsonl")));
    EXPECT_EQ(r.exit_code, 1) << r.output;
    std::map<std::string, nlohmann::json> log;
    std::istringstream lines(file_bytes(dir / "log.jsonl"));
    for (std::string line; std::getline(lines, line);) {
        const auto j = nlohmann::json::parse(line);  // every line whole
        log[j["name"]] = j;
    }
    ASSERT_EQ(log.size(), 5u);
    for (const auto& [job, file] :
         {std::pair{"big", "big.png"}, {"jpeg", "big.jpg"}, {"exr", "big.exr"}, {"tiff", "big.tif"}}) {
        EXPECT_EQ(log[job]["status"], "failed") << job;
        EXPECT_NE(log[job]["error"].get<std::string>().find(std::string(file) + ": cannot write: File too large"),
                  std::string::npos)
            << log[job]["error"];
        EXPECT_FALSE(std::filesystem::exists(dir / file)) << file;
    }
    EXPECT_EQ(log["tiny"]["status"], "done");
    EXPECT_TRUE(std::filesystem::exists(dir / "tiny.png"));
    EXPECT_TRUE(temporaries_in(dir.path()).empty());
}

TEST(Outputs, AFolderInTheWayOfTheDisplayLeavesTheEarlierExrAlone) {
    TempDir dir;
    dir.write("prev.exr", "earlier");
    std::filesystem::create_directories(dir / "dir.png");
    const CommandResult r = run(shade_command("render -q " + duck() + " --width 32 --height 32 -o " +
                                              quote(dir / "prev.exr") + " --display " + quote(dir / "dir.png")));
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.output.find("dir.png"), std::string::npos) << r.output;
    EXPECT_EQ(file_bytes(dir / "prev.exr"), "earlier");
    EXPECT_TRUE(temporaries_in(dir.path()).empty());
}

/// Starts shade in the background with `args`; its pid.
pid_t spawn_shade(const std::vector<std::string>& args) {
    std::vector<std::string> argv_text = {(executable_dir() / "shade").string()};
    argv_text.insert(argv_text.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : argv_text) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
    EXPECT_EQ(posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
    return pid;
}

TEST(Signals, ATerminatedWriteLeavesNoTemporaryAndExitsWith128PlusTheSignal) {
    for (int signal_number : {SIGTERM, SIGINT, SIGHUP}) {
        TempDir dir;
        dir.write("a.exr", "earlier exr");
        dir.write("a.png", "earlier png");
        // The EXR's temporary file exists while the 2048² PNG after it is encoded.
        const pid_t pid =
            spawn_shade({"render", "-q", models_dir() / "Duck" / "glTF-Binary" / "Duck.glb", "--width", "2048",
                         "--height", "2048", "-o", (dir / "a.exr").string(), "--display", (dir / "a.png").string()});
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
        while (temporaries_in(dir.path()).empty() && std::chrono::steady_clock::now() < deadline) {
            std::this_thread::sleep_for(std::chrono::microseconds(500));
        }
        ASSERT_FALSE(temporaries_in(dir.path()).empty()) << "no temporary file seen";
        kill(pid, signal_number);
        int status = 0;
        waitpid(pid, &status, 0);
        ASSERT_TRUE(WIFEXITED(status)) << "signal " << signal_number;
        EXPECT_EQ(WEXITSTATUS(status), 128 + signal_number);
        EXPECT_TRUE(temporaries_in(dir.path()).empty()) << "signal " << signal_number;
        EXPECT_EQ(file_bytes(dir / "a.exr"), "earlier exr");
        EXPECT_EQ(file_bytes(dir / "a.png"), "earlier png");
    }
}

TEST(Signals, ATerminatedBatchLeavesAWholeLineForEveryJobItFinished) {
    TempDir dir;
    dir.write("c.yaml", "image: {width: 512, height: 512}\n");
    std::string jobs = "jobs:\n";
    for (int i = 0; i < 12; ++i)
        jobs += "  - {name: j" + std::to_string(i) + ", scene: " + duck() + ", config: c.yaml}\n";
    dir.write("jobs.yaml", "output_dir: out\n" + jobs);
    const pid_t pid = spawn_shade({"batch", "-q", "--jobs", "1", "--threads", "1", (dir / "jobs.yaml").string(),
                                   "--log", (dir / "log.jsonl").string()});
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (file_bytes(dir / "log.jsonl").find('\n') == std::string::npos &&
           std::chrono::steady_clock::now() < deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    kill(pid, SIGTERM);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
    const std::string log = file_bytes(dir / "log.jsonl");
    ASSERT_FALSE(log.empty());
    EXPECT_EQ(log.back(), '\n');
    std::istringstream lines(log);
    int count = 0;
    for (std::string line; std::getline(lines, line); ++count) {
        const auto j = nlohmann::json::parse(line);
        EXPECT_EQ(j["status"], "done");
        EXPECT_TRUE(std::filesystem::exists(dir / "out" / (j["name"].get<std::string>() + ".exr")));
    }
    EXPECT_GE(count, 1);
    EXPECT_LT(count, 12);  // it was stopped part way
    EXPECT_TRUE(temporaries_in(dir.path()).empty());
}

}  // namespace
}  // namespace shade
