#!/usr/bin/python3
"""Runs the shell commands of the README's and docs/*.md's code blocks, so the docs cannot drift.

Every line of a ```sh, ```bash or ```console block is a command. Each one that runs on
bundled files is run in a copy of the repository's examples, configs, scripts and docs
(the build linked in, `shade` on PATH), at a small image size where the command takes
one, and the test fails when one exits non-zero. A command is left out only for a
reason printed beside it: a usage synopsis (placeholders in capitals, checked against
--help by Cli.TheReadmesUsageNamesEveryFlagThereIsAndOnlyThose), one that builds (the
Quick start's two commands: the demo, and the test command that runs this), or one that
needs a Slurm cluster (scripts/farm_test.sh runs that on one it starts).

It also checks that every relative link leads to a file and heading that exist, that
every table of numbers in them follows a `<!-- numbers: COMMAND -->`
line naming the command that made them (scripts/readme_numbers.sh runs those), and that a
YAML block quoting a bundled file (named just above it) reads as that file.

Usage: tests/readme_commands.py REPO BUILD_BIN [--list]
"""
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time

FENCE = re.compile(r"^\s*```(\w*)\s*$")
SHELL_BLOCKS = {"sh", "bash", "console", "shell"}
# A synopsis names its arguments in capitals: SCENE.gltf, IN.exr, OUT.png, [--width W].
PLACEHOLDER = re.compile(r"(?<![\w.-])[A-Z][A-Z0-9_]*(?![\w])")
BUILDS = {
    "bash scripts/demo.sh": "the Quick start's demo: installs and builds (CI builds the same)",
    "bash scripts/test.sh": "the Quick start's test command: the command that runs this test",
}
# Commands that take an image size: they run at SMALL unless they set one.
# (trade and chart default to small images already.)
SIZED = ("shade render", "shade compare")
SMALL = ["--width", "64", "--height", "48"]


def commands(path):
    """(line number, command) of every shell line in the file's code blocks."""
    out, lang, pending, start = [], None, "", 0
    for number, line in enumerate(open(path, encoding="utf-8"), 1):
        fence = FENCE.match(line)
        if fence:
            lang = None if lang is not None else fence.group(1)
            continue
        if lang not in SHELL_BLOCKS:
            continue
        text = line.rstrip("\n")
        if not pending:
            start = number
        if text.endswith("\\"):
            pending += text[:-1] + " "
            continue
        text = (pending + text).strip()
        pending = ""
        text = re.sub(r"\s+#\s.*$", "", text)  # a trailing comment (not out/f.###.exr)
        if text.startswith("$ "):
            text = text[2:]
        if text and not text.startswith("#"):
            out.append((start, text))
    return out


def why_skipped(command):
    for prefix, reason in BUILDS.items():
        if command.startswith(prefix):
            return reason
    if re.search(r"(^|\s)sbatch\s", command):
        return "needs a Slurm cluster: scripts/farm_test.sh runs it on one it starts"
    if PLACEHOLDER.search(command) or command.startswith("["):
        return "a usage synopsis (its flags are checked against --help)"
    return None


def small(command):
    words = shlex.split(command)
    as_shade = re.sub(r"^build/bin/shade ", "shade ", command)
    for prefix in SIZED:
        if as_shade.startswith(prefix) and "--width" not in words and "--height" not in words:
            return command + " " + " ".join(SMALL)
    return command


NUMBERS = re.compile(r"^<!-- numbers: (.*) -->$")


def doc_files(repo):
    """The README and the pages of docs/, as paths relative to the repository."""
    return ["README.md"] + sorted("docs/" + f for f in os.listdir(os.path.join(repo, "docs")) if f.endswith(".md"))


def tables_without_their_command(repo):
    """Every table of the README and docs/ with a number in its body must follow a
    `<!-- numbers: COMMAND -->` line naming a command that exists (scripts/readme_numbers.sh
    runs them), or `none` with the reason. Returns the problems found."""
    problems = []
    for doc in doc_files(repo):
        problems += tables_of(repo, doc)
    return problems


def tables_of(repo, doc):
    lines = open(os.path.join(repo, doc), encoding="utf-8").read().split("\n")
    targets = set()
    for root, _, names in os.walk(repo, followlinks=True):
        if "CMakeLists.txt" in names and "/build" not in root:
            targets |= set(re.findall(r"add_executable\((\w+)", open(os.path.join(root, "CMakeLists.txt")).read()))
    problems = []
    for i, line in enumerate(lines):
        if not line.startswith("|") or (i > 0 and lines[i - 1].startswith("|")):
            continue
        end = i
        while end < len(lines) and lines[end].startswith("|"):
            end += 1
        if not any(re.search(r"\d", row) for row in lines[i + 2:end]):
            continue
        match = NUMBERS.match(lines[i - 1]) if i > 0 else None
        if not match:
            problems.append(f"{doc}:{i + 1}: a table of numbers with no <!-- numbers: COMMAND --> line above it")
            continue
        command = match.group(1).split("  #")[0].strip()
        words = shlex.split(command)
        if words[0] == "none":
            if "#" not in match.group(1):
                problems.append(f"{doc}:{i}: 'none' needs its reason after a #")
        elif words[0] == "bash" and not os.path.exists(os.path.join(repo, words[1])):
            problems.append(f"{doc}:{i}: {words[1]} does not exist")
        elif words[0].startswith("build/bin/") and words[0][len("build/bin/"):] not in targets:
            problems.append(f"{doc}:{i}: {words[0]} is no executable the build makes")
    return problems


def quoted_files_that_differ(repo):
    """A ```yaml block right after a line naming a bundled file (`examples/....yaml`)
    quotes that file: it must read as the same YAML. Returns the problems found."""
    import yaml  # Debian's python3-yaml (scripts/setup.sh)

    problems = []
    for doc in doc_files(repo):
        problems += quoted_in(repo, doc, yaml)
    return problems


def quoted_in(repo, doc, yaml):
    lines = open(os.path.join(repo, doc), encoding="utf-8").read().split("\n")
    problems = []
    for i, line in enumerate(lines):
        if line.strip() != "```yaml" or i < 2:
            continue
        named = re.findall(r"`([\w./-]+\.ya?ml)`", lines[i - 1] + " " + lines[i - 2])
        path = next((os.path.join(repo, n) for n in named if os.path.isfile(os.path.join(repo, n))), None)
        if not path:
            continue
        end = lines.index("```", i + 1)
        if yaml.safe_load("\n".join(lines[i + 1:end])) != yaml.safe_load(open(path, encoding="utf-8")):
            problems.append(f"{doc}:{i + 1}: the block quoting {os.path.relpath(path, repo)} is not that file")
    return problems


def slug(heading):
    """A heading's anchor as GitHub makes it: lower case, punctuation dropped, spaces as '-'."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower().replace("`", ""))
    return text.replace(" ", "-")


def links_that_lead_nowhere(repo):
    """Every relative link of the README and docs/ names a file that exists and, with a
    #fragment, a heading of that file. Returns the problems found."""
    problems = []
    for doc in doc_files(repo):
        text = open(os.path.join(repo, doc), encoding="utf-8").read()
        for m in re.finditer(r"\]\(([^)\s]+)\)", text):
            target = m.group(1)
            if re.match(r"^[a-z]+:", target):
                continue  # http:, mailto:
            path, _, fragment = target.partition("#")
            file = os.path.normpath(os.path.join(os.path.dirname(os.path.join(repo, doc)), path)) if path else \
                os.path.join(repo, doc)
            line = text.count("\n", 0, m.start()) + 1
            if not os.path.exists(file):
                problems.append(f"{doc}:{line}: the link to {target} names no file")
            elif fragment and file.endswith(".md"):
                headings = {slug(h) for h in re.findall(r"^#+ (.*)$", open(file, encoding="utf-8").read(), re.M)}
                if fragment not in headings:
                    problems.append(f"{doc}:{line}: the link to {target} names no heading of {os.path.relpath(file, repo)}")
    return problems


def workspace(repo, build_bin):
    root = tempfile.mkdtemp(prefix="shade-readme.")
    for folder in ("examples", "configs", "scripts", "docs"):
        shutil.copytree(os.path.join(repo, folder), os.path.join(root, folder), symlinks=True)
    os.makedirs(os.path.join(root, "build"))
    os.symlink(os.path.abspath(build_bin), os.path.join(root, "build", "bin"))
    return root


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    repo, build_bin = sys.argv[1], sys.argv[2]
    files = [os.path.join(repo, f) for f in doc_files(repo)]
    found = [(os.path.relpath(f, repo), n, c) for f in files for n, c in commands(f)]
    if "--list" in sys.argv:
        for where, number, command in found:
            print(f"{where}:{number}: {command}  [{why_skipped(command) or 'run'}]")
        return

    problems = tables_without_their_command(repo) + quoted_files_that_differ(repo) + links_that_lead_nowhere(repo)
    for problem in problems:
        print(problem)
    root = workspace(repo, build_bin)
    env = dict(os.environ, PATH=os.path.join(root, "build", "bin") + os.pathsep + os.environ["PATH"])
    failed, ran, skipped = [], 0, 0
    try:
        for where, number, command in found:
            reason = why_skipped(command)
            if reason:
                skipped += 1
                print(f"skip {where}:{number}: {command}  ({reason})")
                continue
            run = small(command)
            started = time.monotonic()
            result = subprocess.run(["bash", "-c", "set -euo pipefail; " + run], cwd=root, env=env,
                                    stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            ran += 1
            seconds = time.monotonic() - started
            status = "ok  " if result.returncode == 0 else f"FAIL (exit {result.returncode})"
            print(f"{status} {where}:{number}: {run}  ({seconds:.1f} s)")
            if result.returncode != 0:
                failed.append(f"{where}:{number}: {command}")
                print("    " + "\n    ".join(result.stdout.strip().splitlines()[-10:]))
    finally:
        shutil.rmtree(root, ignore_errors=True)
    print(f"readme commands: {ran} run, {skipped} skipped, {len(failed)} failed; "
          f"{len(problems)} tables without their command, quoted files that differ or links that lead nowhere")
    if problems:
        sys.exit(1)
    if failed:
        print("failed:\n  " + "\n  ".join(failed))
        sys.exit(1)


if __name__ == "__main__":
    main()
