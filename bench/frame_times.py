#!/usr/bin/env python3
"""Frame times of btf-view's renderers in the shape of thesis table 5.2, and GPU memory per
texture in the shape of table 5.3, measured side by side in one run.

usage: bench/frame_times.py [--scene scenes/stones.json] [--size 1024x768] [--frames 3]
                            [--lods 0,1,2,3,4] [--out out/bench] [--bin build/bin]

Synthesizes the scene twice (btf.mean=direct and fit, 1 spp) unless the packages exist, then
times every configuration with `btf-view --headless --frames N --stats` (each frame ends with
glFinish; the median frame is reported). The thesis's figures (2011 GPU, lod 0) are printed
beside ours; on llvmpipe (CPU) expect absolute numbers far below them: the ratios between
rows are what compares.

This is the command-line path (btf-view's own timing, lods 0..4); the report's runtime
section (scripts/report/runtime.py, bench-gl_runtime_sweep) measures table 5.2 in-process
together with each setting's error against Embree.
"""
import argparse
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "build", "bin")
THESIS = os.path.join(ROOT, "bench", "thesis-figures.json")


def run(cmd):
    result = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if result.returncode != 0:
        sys.exit("bench: " + " ".join(cmd) + " failed: " + result.stderr.strip().splitlines()[-1])


def package(scene, out, mean):
    path = os.path.join(out, "%s-%s.btf.exr" % (os.path.basename(scene)[:-5], mean))
    if not os.path.exists(path):
        run([os.path.join(BIN, "btf-synth"), scene, "-o", path, "-q", "--set", "btf.spp=1",
             "--set", "btf.mean=" + mean])
    return path


def frame(pkg, out, size, frames, extra):
    stats = os.path.join(out, "stats.json")
    run([os.path.join(BIN, "btf-view"), pkg, "--headless", "-q", "-o", os.path.join(out, "f.exr"),
         "--size", size, "--frames", str(frames), "--view", "0,0", "--light", "30,45",
         "--stats", stats] + extra)
    with open(stats) as f:
        return json.load(f)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default=os.path.join(ROOT, "scenes", "stones.json"))
    parser.add_argument("--size", default="1024x768")
    parser.add_argument("--frames", type=int, default=3)
    parser.add_argument("--lods", default="0,1,2,3,4")
    parser.add_argument("--out", default=os.path.join(ROOT, "out", "bench"))
    parser.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"),
                        help="folder with btf-synth and btf-view")
    args = parser.parse_args()
    global BIN
    BIN = args.bin
    os.makedirs(args.out, exist_ok=True)
    lods = [float(x) for x in args.lods.split(",")]
    thesis = {}
    if os.path.exists(THESIS):
        with open(THESIS) as f:
            thesis = json.load(f)
    fps_5_2 = thesis.get("table_5_2_fps_1024x768_lod0", {})

    direct = package(args.scene, args.out, "direct")
    fit = package(args.scene, args.out, "fit")

    relief = frame(direct, args.out, args.size, args.frames, ["--mode", "relief"])
    renderer = relief["renderer"]
    print("# Frame times at %s on %s, median of %d frames (ms); thesis fps at lod 0 beside"
          % (args.size, renderer, args.frames))
    print()
    print("| renderer | preset | " + " | ".join("lod %g" % l for l in lods) + " | thesis fps (lod 0) |")
    print("|---|---|" + "---|" * len(lods) + "---|")
    print("| relief | - | %.0f (any lod) |" % relief["timing"]["median_ms"] + " |" * (len(lods) - 1)
          + " - |")
    rows = [("full", "full interpolation", direct), ("mean", "interpolate mean only", direct),
            ("fit", "use fitted mean model", fit)]
    for interp, thesis_name, pkg in rows:
        for preset in ("16,4,4", "8,2,2"):
            times = []
            for lod in lods:
                s = frame(pkg, args.out, args.size, args.frames,
                          ["--mode", "btf", "--interp", interp, "--components", preset,
                           "--lod", "%g" % lod])
                times.append(s["timing"]["median_ms"])
            ref = fps_5_2.get(thesis_name, {}).get(preset.replace(",", "/"), "")
            print("| BTF %s | %s | " % (interp, preset.replace(",", "/"))
                  + " | ".join("%.0f" % t for t in times) + " | %s |" % ref)
    print()
    print("# GPU memory per texture (bytes), package %s" % os.path.basename(direct))
    print()
    print("| texture | size | bytes |")
    print("|---|---|---|")
    for t in relief["gpu_memory"]["textures"]:
        print("| %s | %dx%d x %d %s | %d |" % (t["name"], t["width"], t["height"], t["channels"],
                                             t["format"], t["bytes"]))
    total = relief["gpu_memory"]["total_bytes"]
    ref = thesis.get("table_5_3_texture_bytes_16_4_4", {}).get("total", 0)
    print("| total | | %d (thesis table 5.3: %d, ratio %.2f) |" % (total, ref, total / ref if ref else 0))


if __name__ == "__main__":
    main()
