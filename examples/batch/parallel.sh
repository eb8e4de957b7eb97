#!/usr/bin/env bash
# GNU parallel over hosts (or local slots): each runs one shard; together every job
# renders once. From the repository root, on hosts that share it:
#   bash examples/batch/parallel.sh 4 [--sshlogin host1,host2 ...] [--joblog FILE]
# Arguments after the shard count go to parallel. scripts/farm_test.sh runs this.
set -euo pipefail
shards=${1:-4}
shift || true
mkdir -p out/batch
# A shard with a failed job exits 1, and parallel exits with the number of failed shards.
seq 0 $((shards - 1)) | parallel "$@" --line-buffer \
  build/bin/shade batch examples/batch/jobs.yaml --resume --quiet --shard {}/"$shards" --log out/batch/log-{}.jsonl
