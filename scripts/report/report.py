#!/usr/bin/python3
"""The evaluation report (thesis chapter 5): runs the project's sweeps and writes
OUT/index.md with its plots and pictures under OUT/img.

    scripts/report.sh [--small] [--out DIR] [--results DIR] [--sections a,b] [--no-run]

Sections (one module each in scripts/report/, run in this order):
  synthesis    accuracy vs time of btf-synth stage 1 (spp, height resolution, bounces), table 5.1
  compression  component presets, border modes, mean encodings: MSE vs size and PCA time,
               tables 5.4, fig. 5.3, section 5.3.2
  runtime      interpolation modes, presets, relief steps: error vs frame time, tables 5.2, 5.3
  filtering    small renders against box-filtered Embree: BTF vs mipmapped vs plain relief
  curved       curved base surfaces: relief vs BTF on the torus (fig. 5.7)
  environment  sky lighting: the 81 light directions against converged Embree as the sky
               sharpens, frame times under the sky and the refold time

Each module has run(ctx), which runs binaries and writes raw results under
ctx.results/NAME, and section(ctx), which turns them into Markdown. --small is the quick
version the test suite runs (tiny sizes, a few settings) so that the report cannot rot.
"""

from __future__ import annotations

import argparse
import datetime
import importlib
import json
import os
import platform
import re
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import Context, ReportError, table  # noqa: E402

SECTIONS = ["synthesis", "compression", "runtime", "filtering", "curved", "environment"]


def source_state(root: Path, out: Path) -> dict:
    """The commit the runs were made from, and whether the tree had other changes (the
    report's own folder does not count)."""
    try:
        commit = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"],
                                capture_output=True, text=True).stdout.strip() or "unknown"
        own = out.relative_to(root) if out.is_relative_to(root) else None
        exclude = [f":!{own}"] if own else []
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--", ".",
                                *exclude], capture_output=True, text=True).stdout.strip()
    except OSError:
        commit, dirty = "unknown", ""
    return {"commit": commit, "dirty": bool(dirty),
            "date": datetime.datetime.now().strftime("%Y-%m-%d %H:%M")}


def machine_lines(state: dict) -> list[str]:
    cpu = "unknown CPU"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return [
        f"- Machine: {cpu}, {os.cpu_count()} logical cores, {platform.system()} "
        f"{platform.release()}; OpenGL through Mesa llvmpipe (a CPU rasterizer) unless the "
        f"runtime section says otherwise.",
        f"- Measured at commit `{state['commit']}`"
        f"{' (with uncommitted changes)' if state['dirty'] else ''} on {state['date']}.",
    ]


def check_links(text: str, out: Path) -> None:
    """Every picture the report shows exists and is a PNG; no table cell says nan or inf."""
    for target in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text):
        path = out / target
        if not path.is_file() or path.read_bytes()[:8] != b"\x89PNG\r\n\x1a\n":
            raise ReportError(f"the report shows {target}, which is not a PNG in {out}")
    for line in text.splitlines():
        if line.startswith("|") and re.search(r"\b(nan|inf)\b", line, re.IGNORECASE):
            raise ReportError(f"non-finite value in a table row: {line}")


def main() -> int:
    root = Path(__file__).resolve().parents[2]
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--small", action="store_true", help="quick mode (the test suite's)")
    parser.add_argument("--out", type=Path, default=None,
                        help="report folder (default docs/report, or out/report-small with --small)")
    parser.add_argument("--results", type=Path, default=None,
                        help="raw results folder (default out/report-results[-small])")
    parser.add_argument("--bin", type=Path, default=root / "build" / "bin", help="binaries")
    parser.add_argument("--sections", default=",".join(SECTIONS),
                        help="comma-separated subset, in any order (default: all)")
    parser.add_argument("--no-run", action="store_true",
                        help="only rebuild the Markdown from existing results")
    parser.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args()

    suffix = "-small" if args.small else ""
    out = (args.out or (root / ("out/report-small" if args.small else "docs/report"))).resolve()
    results = (args.results or (root / f"out/report-results{suffix}")).resolve()
    names = [s for s in args.sections.split(",") if s]
    unknown = [s for s in names if s not in SECTIONS]
    if unknown:
        print(f"report: unknown section '{unknown[0]}' (known: {', '.join(SECTIONS)})",
              file=sys.stderr)
        return 2
    if not (args.bin / "btf-synth").exists():
        print(f"report: {args.bin}/btf-synth not found (run scripts/build.sh first)",
              file=sys.stderr)
        return 2
    thesis_path = root / "bench" / "thesis-figures.json"
    with open(thesis_path) as f:
        thesis = json.load(f)

    img = out / "img"
    img.mkdir(parents=True, exist_ok=True)
    results.mkdir(parents=True, exist_ok=True)
    ctx = Context(root=root, bin=args.bin.resolve(), results=results, out=out, img=img,
                  small=args.small, threads=args.threads, thesis=thesis)

    # Which source the figures come from: recorded when the runs are made, reused by --no-run.
    state_file = results / "source.json"
    if args.no_run and state_file.exists():
        state = json.loads(state_file.read_text())
    else:
        state = source_state(root, out)
        state_file.write_text(json.dumps(state))

    parts, timings = [], []
    for name in [s for s in SECTIONS if s in names]:
        module = importlib.import_module(name)
        start = time.perf_counter()
        try:
            if not args.no_run:
                print(f"report: running {name}", file=sys.stderr, flush=True)
                module.run(ctx)
            parts.append(f'<a id="{name}"></a>\n\n' + module.section(ctx).rstrip() + "\n")
        except ReportError as e:
            print(f"report: {name}: {e}", file=sys.stderr)
            return 1
        seconds = time.perf_counter() - start
        if args.no_run:  # the time the runs took, not this rewrite's
            seconds = state.get("seconds", {}).get(name, seconds)
        state.setdefault("seconds", {})[name] = seconds
        timings.append([name, seconds])
    if not args.no_run:
        state_file.write_text(json.dumps(state))

    head = ["# Evaluation report" + (" (small mode: a smoke test, not the figures)" if args.small else ""),
            "",
            "Regenerated by `scripts/report.sh` from the project's own runs: every figure below was "
            "measured by the command that wrote this page; the thesis's figures come from "
            "`bench/thesis-figures.json` (Ecke 2012, chapter 5). Times are wall-clock seconds on "
            "this machine, so only ratios measured in the same run compare directly.",
            "", *machine_lines(state), ""]
    contents = ["## Contents", ""] + [f"- [{n}](#{n})" for n, _ in timings] + [""]
    foot = ["## How long this report took", "", table(["section", "wall time [s]"], timings)]
    text = "\n".join(head + contents) + "\n" + "\n".join(parts) + "\n" + "\n".join(foot)
    try:
        check_links(text, out)
    except ReportError as e:
        print(f"report: {e}", file=sys.stderr)
        return 1
    # Atomic: a half-written report never replaces a good one.
    index = out / "index.md"
    tmp = index.with_suffix(".md.tmp-report")
    tmp.write_text(text)
    os.replace(tmp, index)
    print(f"report: wrote {index}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
