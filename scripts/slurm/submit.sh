#!/usr/bin/env bash
# Batch synthesis on a Slurm cluster (README, "Batch synthesis and Slurm"):
#   scripts/slurm/submit.sh SCENE.json... -o DIR [--split N] [--set KEY=VALUE]...
#                           [--btf-synth PATH] [--mem MB] [--time MINUTES] [-- SBATCH ARGS...]
# submits one job array: a task per scene, or with --split N a task per scene slice (task
# s N + i traces slice i of scene s into DIR/parts/), and with --split a merge job that waits
# for the whole array (--dependency=afterok) and merges every scene into DIR/NAME.btf.exr and
# DIR/batch.json. Each task asks for the memory and time btf-synth --dry-run estimates (the
# most any scene needs, with a margin) unless --mem / --time say otherwise; logs go to
# DIR/logs/ (task-JOB_TASK.log, merge-JOB.log, JSON lines). Prints "array JOBID" and, with
# --split, "merge JOBID". Submitting the same command again after a failure redoes only what
# is missing: every task skips a package (or part) that is already current.
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
synth=${BTF_SYNTH:-$here/../../build/bin/btf-synth}
scenes=()
sets=()
out="" split=0 mem="" minutes="" sbatch_extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    -o) out=$2; shift 2 ;;
    --split) split=$2; shift 2 ;;
    --set) sets+=(--set "$2"); shift 2 ;;
    --btf-synth) synth=$2; shift 2 ;;
    --mem) mem=$2; shift 2 ;;
    --time) minutes=$2; shift 2 ;;
    --) shift; sbatch_extra=("$@"); break ;;
    -*) echo "submit.sh: unknown option $1" >&2; exit 2 ;;
    *) scenes+=("$(realpath "$1")"); shift ;;
  esac
done
[ ${#scenes[@]} -gt 0 ] && [ -n "$out" ] || { sed -n '2,13p' "$0" >&2; exit 2; }
[[ "$split" =~ ^[0-9]+$ ]] && [ "$split" -le 81 ] || { echo "submit.sh: --split must be 0..81" >&2; exit 2; }
[ -x "$synth" ] || { echo "submit.sh: no btf-synth at $synth (build it, or --btf-synth PATH)" >&2; exit 1; }
synth=$(realpath "$synth")
mkdir -p "$out/logs"
out=$(realpath "$out")

# The estimate of every scene: the largest peak memory, the longest trace and stage 2.
if [ -z "$mem" ] || [ -z "$minutes" ]; then
  estimates=$(for scene in "${scenes[@]}"; do "$synth" "$scene" "${sets[@]}" --dry-run -q || exit 1; done)
  read -r est_mem est_task est_merge < <(python3 -c '
import json, math, sys
split = int(sys.argv[1])
rows = [json.loads(line) for line in sys.stdin if line.strip()]
mib = max(r["peak_memory_bytes"] for r in rows) / 2**20
s = rows and [r["seconds"] for r in rows]
# A slice traces 1/N of the views; every task sets up the mesh; the merge job runs stage 2.
task = max(x["setup"] + x["trace"] / max(split, 1) + (0 if split else x["stage2"]) for x in s)
merge = sum(x["stage2"] for x in s)
# Margins: 1.5x memory plus 256 MiB, 3x time plus 5 minutes, for machines slower than this one.
print(math.ceil(mib * 1.5 + 256), math.ceil(task * 3 / 60 + 5), math.ceil(merge * 3 / 60 + 5))
' "$split" <<< "$estimates")
  mem=${mem:-$est_mem}
  minutes=${minutes:-$est_task}
fi
merge_minutes=${minutes}
[ -n "${est_merge:-}" ] && merge_minutes=$est_merge

items=${#scenes[@]}
[ "$split" -gt 0 ] && items=$((items * split))
batch=("$synth" batch "${scenes[@]}" -o "$out" "${sets[@]}" --log-format json)
[ "$split" -gt 0 ] && batch+=(--split "$split")
quoted=$(printf '%q ' "${batch[@]}")

# The task index is passed explicitly (I/items), so a partial array (--array=2,5) maps the same.
array=$(sbatch --parsable --job-name=btf-batch --array="0-$((items - 1))" --mem="${mem}M" \
  --time="$minutes" --output="$out/logs/task-%A_%a.log" "${sbatch_extra[@]}" \
  --wrap "exec $quoted --task \$SLURM_ARRAY_TASK_ID/$items")
echo "array ${array%%;*}"
if [ "$split" -gt 0 ]; then
  merge=$(sbatch --parsable --job-name=btf-merge --dependency="afterok:${array%%;*}" \
    --mem="${mem}M" --time="$merge_minutes" --output="$out/logs/merge-%j.log" \
    "${sbatch_extra[@]}" --wrap "exec $quoted")
  echo "merge ${merge%%;*}"
fi
