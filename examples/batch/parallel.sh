#!/usr/bin/env bash
# GNU parallel over hosts (or local slots): each runs one shard; together every job
# renders once. From the repository root, on hosts that share it:
#   bash examples/batch/parallel.sh 4 [--sshlogin host1,host2 ...]
set -euo pipefail
shards=${1:-4}
shift || true
mkdir -p out/batch
seq 0 $((shards - 1)) | parallel "$@" --line-buffer \
  build/bin/shade batch examples/batch/jobs.yaml --resume --quiet --shard {}/"$shards" --log out/batch/log-{}.jsonl
# Any failed job in any shard's log fails the whole run.
if grep -q '"status":"failed"' out/batch/log-*.jsonl; then exit 1; fi
