#!/usr/bin/env bash
# The batch figures of the README ("Batch synthesis and Slurm"), one command:
#   bench/batch_figures.sh [--quick] [--bin build/bin] [--out DIR]
# 1. Materials per hour: a batch of 8 scenes at the default btf settings (R 64, 4 spp),
#    --jobs 1 and --jobs 2 on this machine, one after the other.
# 2. The resume check: the finished batch run again (every package read back and skipped).
# 3. One scene (stones) split 4 ways + merged on a one-node Slurm cluster vs one process: CPU
#    seconds and wall time, the measured per-view cost and what 81 machines would take.
#    Needs root and slurm-wlm (tests/slurm/cluster.sh); skipped otherwise.
# --quick runs it all at R 16, 1 spp (a check of the script, not figures). Prints a Markdown
# table and writes DIR/figures.json (default out/bench-batch).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
source "$root/bench/figures_args.sh"
figures_args "$0" 2,12 "$root/out/bench-batch" "$@"
settings=(--set btf.resolution=64 --set btf.spp=4)
[ "$quick" = 1 ] && settings=(--set btf.resolution=16 --set btf.spp=1)
synth=$bin/btf-synth
scenes=()
for name in anisotropic islands objects plane sphere stones text torus; do scenes+=("$root/scenes/$name.json"); done

since() { awk -v t0="$1" -v t1="$(date +%s.%N)" 'BEGIN { print t1 - t0 }'; }
wall() { local t0; t0=$(date +%s.%N); "$@" >/dev/null; since "$t0"; }
echo "bench: batch of ${#scenes[@]}, --jobs 1" >&2
wall_jobs1=$(wall "$synth" batch "${scenes[@]}" -o "$out/jobs1" --jobs 1 -q "${settings[@]}")
echo "bench: batch of ${#scenes[@]}, --jobs 2" >&2
wall_jobs2=$(wall "$synth" batch "${scenes[@]}" -o "$out/jobs2" --jobs 2 -q "${settings[@]}")
echo "bench: resume check on the finished batch" >&2
cp "$out/jobs1/batch.json" "$out/jobs1/batch.first.json"  # the resume run writes its own
wall_resume=$(wall "$synth" batch "${scenes[@]}" -o "$out/jobs1" -q "${settings[@]}")

echo "bench: stones, one process" >&2
"$synth" batch "$root/scenes/stones.json" -o "$out/single" -q "${settings[@]}"
slurm_wall=null submit_s=null
if [ "$(id -u)" -eq 0 ] && command -v slurmctld >/dev/null; then
  echo "bench: stones split 4 + merge on a one-node Slurm cluster" >&2
  cluster=$(mktemp -d /tmp/btf-bench-slurm-XXXXXX)
  trap '"$root/tests/slurm/cluster.sh" stop "$cluster" >/dev/null; rm -rf "$cluster"' EXIT
  export SLURM_CONF="$cluster/slurm.conf"
  "$root/tests/slurm/cluster.sh" start "$cluster" >/dev/null
  t0=$(date +%s.%N)
  "$root/scripts/slurm/submit.sh" "$root/scenes/stones.json" -o "$out/split" --split 4 \
    --btf-synth "$synth" "${settings[@]}" >/dev/null
  submit_s=$(since "$t0")  # submit.sh's own --dry-run estimate
  while [ -n "$(squeue -h)" ]; do sleep 0.2; done
  slurm_wall=$(since "$t0")
else
  echo "bench: not root or no Slurm: the split figure is left out" >&2
fi

python3 - "$out" "$wall_jobs1" "$wall_jobs2" "$wall_resume" "$slurm_wall" "$submit_s" "$(nproc)" "${settings[*]}" <<'PY'
import glob, json, sys
out, w1, w2, wr, ws, submit, cores, settings = sys.argv[1:]
w1, w2, wr = float(w1), float(w2), float(wr)
load = lambda f: json.load(open(f))
b1, b2 = load(out + "/jobs1/batch.first.json"), load(out + "/jobs2/batch.json")
n = len(b1["scenes"])
fig = {"settings": settings, "cores": int(cores), "scenes": n,
       "jobs1": {"wall_s": w1, "cpu_s": b1["cpu_seconds"], "materials_per_hour": 3600 * n / w1},
       "jobs2": {"wall_s": w2, "cpu_s": b2["cpu_seconds"], "materials_per_hour": 3600 * n / w2},
       "resume_check": {"wall_s": wr, "per_scene_s": wr / n}}
single = load(out + "/single/batch.json")
stats = load(out + "/single/stones.stats.json")
fig["single"] = {"wall_s": single["seconds"], "cpu_s": single["cpu_seconds"],
                 "setup_s": stats["seconds"]["setup"], "trace_s": stats["seconds"]["trace"],
                 "package_s": stats["seconds"]["package"]}
print("| figure | value |\n|---|---|")
for j in ("jobs1", "jobs2"):
    print(f"| batch of {n}, --{j[:4]} {j[4]} | {fig[j]['wall_s']:.1f} s wall, {fig[j]['cpu_s']:.1f} CPU s, "
          f"{fig[j]['materials_per_hour']:.0f} materials/hour |")
print(f"| resume check, finished batch of {n} | {wr:.2f} s ({wr / n:.3f} s per package) |")
print(f"| stones, one process | {single['seconds']:.1f} s wall, {single['cpu_seconds']:.1f} CPU s |")
if ws != "null":
    tasks = [load(f) for f in glob.glob(out + "/split/batch.task-*.json")]
    merge = load(out + "/split/batch.json")
    parts = [load(f) for f in glob.glob(out + "/split/parts/*.stats.json")]
    per_view = sum(p["seconds"]["trace"] for p in parts) / 81
    setup = max(p["seconds"]["setup"] for p in parts)
    slice_wall = max(t["seconds"] for t in tasks)
    fig["split4"] = {"wall_s": float(ws), "submit_s": float(submit), "cpu_s": sum(t["cpu_seconds"] for t in tasks) + merge["cpu_seconds"],
                     "slice_wall_s": slice_wall, "merge_wall_s": merge["seconds"],
                     "per_view_trace_s": per_view, "setup_s": setup,
                     "machines81_wall_s": setup + per_view + merge["seconds"]}
    s4 = fig["split4"]
    print(f"| stones, split 4 + merge, one node | {s4['wall_s']:.1f} s wall from submit.sh (its estimate {s4['submit_s']:.1f} s) to done, {s4['cpu_s']:.1f} CPU s |")
    print(f"| longest slice / merge job | {slice_wall:.1f} s / {merge['seconds']:.1f} s |")
    print(f"| per-view trace cost | {per_view:.3f} s |")
    print(f"| 81 machines (setup + one view + merge) | {s4['machines81_wall_s']:.1f} s |")
json.dump(fig, open(out + "/figures.json", "w"), indent=2)
PY
