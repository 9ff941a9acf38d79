#!/usr/bin/env bash
# The btf-export figures of the README ("btf-export"), one command:
#   bench/export_figures.sh [--quick] [--bin build/bin] [--out DIR]
# Synthesizes the default scene (scenes/stones.json at its defaults) into a package and a raw
# BTF, then times each export with btf-export --stats: UTIA PNG and EXR folders, a UTIA PNG
# zip, a UBO2003 JPEG zip and Bonn .btf files (16 components, float and half) from the package,
# and UTIA PNG and Bonn from the raw BTF. Prints a Markdown table (seconds to load the input,
# to export, in all; files; size) and writes DIR/figures.json (default out/bench-export).
# --quick runs it at R 16, 1 spp (a check of the script, not figures).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
source "$root/bench/figures_args.sh"
figures_args "$0" 2,9 "$root/out/bench-export" "$@"
settings=()
[ "$quick" = 1 ] && settings=(--set btf.resolution=16 --set btf.spp=1)
package=$out/stones.btf.exr raw=$out/stones.raw.exr

echo "bench: btf-synth scenes/stones.json ${settings[*]}" >&2
"$bin/btf-synth" "$root/scenes/stones.json" -o "$package" --raw-out "$raw" "${settings[@]}" -q

run() {  # NAME INPUT ARGS...: one export, its --stats kept as DIR/NAME.json
  local name=$1 input=$2; shift 2
  echo "bench: $name" >&2
  "$bin/btf-export" "$input" "$@" --stats "$out/$name.json" -q
}
run package-utia-png "$package" --format utia -o "$out/utia-png"
run package-utia-exr "$package" --format utia --type exr -o "$out/utia-exr"
run package-utia-png-zip "$package" --format utia -o "$out/utia-png.zip"
run package-ubo2003-zip "$package" --format ubo2003 -o "$out/ubo2003.zip"
run package-bonn-16 "$package" --format bonn --components 16 -o "$out/stones-16.btf"
run package-bonn-16-half "$package" --format bonn --components 16 --precision half \
  -o "$out/stones-16-half.btf"
run raw-utia-png "$raw" --format utia -o "$out/raw-utia-png"
run raw-bonn-16 "$raw" --format bonn --components 16 -o "$out/raw-16.btf"

python3 - "$out" "$package" "$raw" <<'EOF'
import json, os, sys
out, package, raw = sys.argv[1:4]
rows = []
for name in sorted(f for f in os.listdir(out) if f.endswith('.json') and f != 'figures.json'):
    s = json.load(open(os.path.join(out, name)))
    if s['error']:
        sys.exit(f"bench: {name}: {s['error']}")
    rows.append(s)
print(f"input: package {os.path.getsize(package) / 2**20:.1f} MiB, "
      f"raw BTF {os.path.getsize(raw) / 2**20:.1f} MiB, R = {rows[0]['resolution']}\n")
print("| input | export | load s | export s | total s | files | size MiB | RGB mse |")
print("|---|---|---|---|---|---|---|---|")
for s in sorted(rows, key=lambda s: (s['input_kind'] != 'package', s['output'])):
    what = s['format'] + ' -> ' + os.path.basename(s['output'])
    mse = f"{s['bonn']['rgb_mse']:.3g}" if 'bonn' in s else ''
    print(f"| {s['input_kind']} | {what} | {s['load_seconds']:.1f} | {s['seconds']:.1f} | "
          f"{s['total_seconds']:.1f} | {s['files']} | {s['bytes'] / 2**20:.1f} | {mse} |")
json.dump(rows, open(os.path.join(out, 'figures.json'), 'w'), indent=2)
EOF
