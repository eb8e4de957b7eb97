#!/usr/bin/python3
"""Checks one farm run for scripts/farm_test.sh against a one-process `shade batch`.

Every job of the list must be in exactly one of the per-task JSON-lines logs (and, with
--progress, named by exactly one per-task progress line), each job's outputs must be
byte-identical to the reference's, and the statuses must be what the run expects:
all done, one named job failed (--failed), or only one shard's jobs rendered and the
rest skipped (--rendered I/N, a resubmission with --resume).
"""
import argparse
import filecmp
import json
import os
import re
import sys

PROGRESS = re.compile(r"^shade: \[\d+/\d+\] (\S+) (done|failed|up to date)\b")


def read_logs(paths):
    entries = {}
    for path in paths:
        for number, line in enumerate(open(path), 1):
            entry = json.loads(line)
            if entry["job"] in entries:
                sys.exit(f"job {entry['job']} ({entry['name']}) is logged twice (again at {path}:{number})")
            entries[entry["job"]] = entry
    return entries


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", help="the folder the run started in (its outputs' paths are relative to it)")
    parser.add_argument("ref_dir", help="the one-process batch's folder")
    parser.add_argument("ref_log", help="the one-process batch's JSON-lines log")
    parser.add_argument("logs", nargs="+", help="the run's per-task JSON-lines logs")
    parser.add_argument("--progress", nargs="*", default=[], help="the run's per-task progress logs")
    parser.add_argument("--failed", help="the name of the one job that must fail")
    parser.add_argument("--rendered", help="I/N: only shard I's jobs are rendered, the others skipped")
    args = parser.parse_args()

    reference = {e["name"]: e for e in (json.loads(line) for line in open(args.ref_log))}
    entries = read_logs(args.logs)
    expected_names = set(reference) | ({args.failed} if args.failed else set())
    if sorted(entries) != list(range(len(expected_names))):
        sys.exit(f"logged job positions {sorted(entries)}, expected 0 to {len(expected_names) - 1}")
    names = sorted(e["name"] for e in entries.values())
    if names != sorted(expected_names):
        sys.exit(f"logged jobs {names}, expected {sorted(expected_names)}")

    counts = {"done": 0, "skipped": 0, "failed": 0}
    for position, entry in sorted(entries.items()):
        status, name = entry["status"], entry["name"]
        counts[status] = counts.get(status, 0) + 1
        if name == args.failed:
            if status != "failed":
                sys.exit(f"job {name} should have failed: {entry}")
            continue
        if args.rendered:
            index, count = (int(x) for x in args.rendered.split("/"))
            wanted = "done" if position % count == index else "skipped"
        else:
            wanted = "done"
        if status != wanted:
            sys.exit(f"job {position} ({name}) is {status}, expected {wanted}: {entry}")
        for output in reference[name]["outputs"]:
            mine, theirs = os.path.join(args.run_dir, output), os.path.join(args.ref_dir, output)
            if not os.path.exists(mine):
                sys.exit(f"{mine} is missing")
            if not filecmp.cmp(mine, theirs, shallow=False):
                sys.exit(f"{mine} differs from the one-process batch's")

    if args.progress:
        seen = {}
        for path in args.progress:
            for line in open(path):
                match = PROGRESS.match(line)
                if match:
                    seen.setdefault(match.group(1), []).append(path)
        repeated = {name: paths for name, paths in seen.items() if len(paths) != 1}
        if sorted(seen) != sorted(expected_names) or repeated:
            sys.exit(f"the progress logs name {sorted(seen)}; repeated: {repeated}")

    print(f"  {len(entries)} jobs, each in one of {len(args.logs)} logs: {counts['done']} done, "
          f"{counts['skipped']} skipped, {counts['failed']} failed; every output byte-identical to one process's")


if __name__ == "__main__":
    main()
