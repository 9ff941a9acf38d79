"""Synthesis accuracy against time (stage 1 of btf-synth) and the preprocessing times of the
thesis's table 5.1 (section 5.1.1) with ours beside them.

run() calls bench-synth_sweep once (spp, height-map size, interreflection bounces x paths,
each against a high-sample reference; bench/synth_sweep.cpp says how each figure is
measured) and btf-synth --stats once on the thesis-like setting; section() reads the two
JSON files and joins the thesis's figures from ctx.thesis.
"""

from __future__ import annotations

import json
import math

from common import ReportError, image, plot, read_json, run_cmd, table

NAME = "synthesis"

# Table 5.1's rows (thesis-figures.json keys, in the thesis's order) against the --stats
# figures that measure the same step in our pipeline: (thesis step, what ours does, a
# function of the stats giving seconds).
STEPS = [
    ("reliefmap", "relief map: slopes and relaxed-cone ratios of the packaged texture "
     "(built beside the PCA)", lambda s: s["package"]["seconds"]["relief_map"]),
    ("reliefrenderer", "Embree trace of all 81 x 81 images (+ mesh and BVH setup)",
     lambda s: s["seconds"]["trace"] + s["seconds"]["setup"]),
    ("filter", "YCbCr + Laplacian pyramids into the level matrices",
     lambda s: s["package"]["compress"]["seconds"]["filter"]),
    ("pcacompress", "PCA of every level and channel",
     lambda s: s["package"]["compress"]["seconds"]["pca"]),
    ("combine", "packing eigen, weight and index textures",
     lambda s: s["package"]["seconds"]["pack"]),
    ("fitmean", "Levenberg-Marquardt fit of the mean (btf.mean = fit)",
     lambda s: s["package"]["compress"]["seconds"]["fit"]),
]


def settings(small: bool) -> dict:
    if small:
        # R = 16, 2 views, a few settings; btf-synth at R = 16 on a 64^2 field: seconds on
        # one core, every code path once.
        return {"sweep": ["--small"],
                "synth": ["btf.resolution=16", "height.size=64"]}
    # The sweep's defaults (R = 64, 3 views, the full setting lists; about 3 minutes on 2
    # cores) and the thesis's setting for table 5.1: stones, R = 64, 512^2 maps, 16/4/4,
    # one sample per pixel (its per-pixel relief mapping describes no supersampling).
    return {"sweep": [], "synth": []}


def run(ctx) -> None:
    s = settings(ctx.small)
    results = ctx.section_results(NAME)
    sweep = results / "sweep.json"
    run_cmd([ctx.bin / "bench-synth_sweep", *s["sweep"], "--threads", ctx.threads,
             "--json", sweep], ctx.log)
    stats = results / "table_5_1.json"
    overrides = ["btf.spp=1", "btf.mean=fit", *s["synth"]]
    run_cmd([ctx.bin / "btf-synth", ctx.root / "scenes" / "stones.json", "-q",
             "-o", results / "stones.btf.exr", "--stats", stats, "--threads", ctx.threads,
             *[a for o in overrides for a in ("--set", o)]], ctx.log)
    # The package itself is not needed here: only its stats, and the overrides that made them.
    (results / "stones.btf.exr").unlink(missing_ok=True)
    (results / "table_5_1_overrides.json").write_text(json.dumps(overrides) + "\n")


def ratio(a: float, b: float):
    """a / b, or None (printed "-") when b is too small to divide by meaningfully."""
    return a / b if b > 1e-6 else None


def pareto(rows: list[dict], time: str = "seconds") -> list[dict]:
    """The rows no other row beats in both time (the field `time`) and error, fastest
    first."""
    front, best = [], float("inf")
    for row in sorted(rows, key=lambda r: (r[time], r["mse"])):
        if row["mse"] < best:
            front.append(row)
            best = row["mse"]
    return front


def same_run(row: dict) -> str:
    """What identifies a traced setting: a row two groups share (16 spp on the finest map)
    is one measurement listed twice."""
    return row["reference"] + json.dumps(row["traced"], sort_keys=True)


def dominator(row: dict, front: list[dict]) -> dict | None:
    """The fastest front row at least as fast and as accurate as `row` (None: on the front)."""
    if any(same_run(r) == same_run(row) for r in front):
        return None
    for r in front:
        if r["seconds"] <= row["seconds"] and r["mse"] <= row["mse"]:
            return r
    return None


def group_table(rows: list[dict], reference: dict, all_rows: list[dict]) -> str:
    """One row per setting; "front" marks the Pareto front over every row of the plot, by
    wall time (what the plot shows) and by CPU time (steadier on a shared machine)."""
    wall = {same_run(r) for r in pareto(all_rows, "seconds")}
    cpu = {same_run(r) for r in pareto(all_rows, "cpu_seconds")}
    return table(["setting", "trace [s]", "CPU [s]", "setup [s]", "runs", "rays", "MSE",
                  "MSE / mean square", "front (wall)", "front (CPU)"],
                 [[r["setting"], r["seconds"], r["cpu_seconds"], r["setup_seconds"], r["runs"],
                   r["rays"], r["mse"], r["mse"] / reference["mean_square"],
                   same_run(r) in wall, same_run(r) in cpu] for r in rows])


def front_text(front: list[dict]) -> str:
    return ", ".join(f"{r['setting']} ({r['seconds']:.3g} s, MSE {r['mse']:.3g})" for r in front)


def dominated_text(rows: list[dict], front: list[dict]) -> str:
    """Which front setting beats each setting off the front, in time and error."""
    out = []
    for row in rows:
        d = dominator(row, front)
        if d is not None:
            out.append(f"{row['setting']} ({row['seconds']:.3g} s, MSE {row['mse']:.3g}) is "
                       f"beaten by {d['setting']}")
    return ("; ".join(out) + ".") if out else "none."


def log_slope(points: list[tuple[float, float]]) -> float | None:
    """Least-squares slope of log y against log x (None with fewer than 2 distinct x)."""
    if len({x for x, _ in points}) < 2:
        return None
    lx = [math.log(x) for x, _ in points]
    ly = [math.log(y) for _, y in points]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    sxx = sum((x - mx) ** 2 for x in lx)
    return sum((x - mx) * (y - my) for x, y in zip(lx, ly)) / sxx


def section(ctx) -> str:
    results = ctx.section_results(NAME)
    sweep = read_json(results / "sweep.json")
    stats = read_json(results / "table_5_1.json")
    if stats.get("error"):
        raise ReportError(f"btf-synth --stats reported an error: {stats['error']}")
    rows = sweep["rows"]
    refs = sweep["references"]
    views = sweep["views"]
    parts = ["## Synthesis: accuracy against time (stage 1, thesis 3.1 and 5.1.1)", ""]
    parts += [
        f"`bench-synth_sweep` traces {len(views)} of the 81 views (indices "
        f"{', '.join(str(v) for v in views)}; every light) for each setting and compares the "
        "BTF images with a high-sample reference of the same scene. Every setting renders "
        "the same rectified framing, so pixel for pixel the images show the same patch of "
        "surface. Error: RGB MSE over the traced views and all lights, each pixel weighted "
        "by the reference's coverage (the part of the pixel the surface covers; uncovered "
        "pixels hold no appearance). Time: the tracer's wall clock for those views "
        f"({sweep['timing']}); mesh and BVH setup apart, as it is paid once per scene. "
        f"Threads: {sweep['threads']}, on a shared machine, so the CPU seconds beside each "
        "time are the steadier measure.", ""]

    stones = [r for r in rows if r["reference"] == "stones"]
    if stones:
        ref = refs["stones"]
        parts += [f"### Stones at R = {sweep['resolution']}: samples per pixel and height-map size",
                  "",
                  f"Reference: {ref['description']} ({ref['seconds']:.3g} s, {ref['rays']:,} "
                  f"rays). Its own noise, a quarter of the MSE between its two independent "
                  f"halves, is {ref['floor_mse']:.3g}; the images' mean square is "
                  f"{ref['mean_square']:.3g}. Settings use seed 0, so none shares a random "
                  "stream with the reference. The height-map rows trace the same surface "
                  "drawn on a coarser grid (the generators place features in texture space; "
                  "the diffuse map follows the height map's size).", ""]
        front = pareto(stones)
        spp_rows = [r for r in stones if r["group"] == "spp"]
        height_rows = [r for r in stones if r["group"] == "height"]
        if spp_rows:
            parts += ["Samples per pixel:", "", group_table(spp_rows, ref, stones)]
            slope = log_slope([(r["traced"]["spp"], r["mse"]) for r in spp_rows])
            if slope is not None:
                parts += [f"The error falls as spp^{slope:.2f} (least-squares slope of log MSE "
                          "against log spp; plain Monte Carlo gives -1, stratified samples do "
                          "better where a pixel holds an edge).", ""]
        if height_rows:
            spp = sorted({r["traced"]["spp"] for r in height_rows})
            shared = [h["setting"] for h in height_rows
                      if any(same_run(h) == same_run(r) for r in spp_rows)]
            note = f" (the {shared[0]} row is the same run as in the spp table)" if shared else ""
            parts += [f"Height-map size, at {', '.join(map(str, spp))} spp{note}:", "",
                      group_table(height_rows, ref, stones)]
        series = []
        if spp_rows:
            series.append({"title": "spp " + ", ".join(str(r["traced"]["spp"]) for r in spp_rows),
                           "style": "points",
                           "points": [(r["seconds"], r["mse"]) for r in spp_rows]})
        if height_rows:
            series.append({"title": "height map " + ", ".join(
                               str(r["traced"]["height_size"]) for r in height_rows),
                           "style": "points",
                           "points": [(r["seconds"], r["mse"]) for r in height_rows]})
        series.append({"title": "Pareto front", "style": "lines",
                       "points": [(r["seconds"], r["mse"]) for r in front]})
        lo = min(r["seconds"] for r in stones)
        hi = max(r["seconds"] for r in stones)
        series.append({"title": "reference's own noise", "style": "lines",
                       "points": [(lo, ref["floor_mse"]), (hi, ref["floor_mse"])]})
        plot(ctx.img / "synthesis_stones.png", series, "trace wall time [s] (log)",
             "RGB MSE against the reference (log)",
             f"Stones, R = {sweep['resolution']}, {len(views)} views x 81 lights",
             logx=True, logy=True)
        parts += [image("img/synthesis_stones.png",
                        "Error against trace time, stones: spp and height-map size, "
                        "Pareto front as a line"),
                  f"Pareto front (wall time): {front_text(front)}. Off the front: "
                  f"{dominated_text(stones, front)}", ""]

    inter = [r for r in rows if r["reference"] == "interreflection"]
    if inter:
        ref = refs["interreflection"]
        scene = sweep["ir_scene"].rsplit("/", 1)[-1]
        parts += ["### Interreflection: bounces and paths", "",
                  f"Scene `{scene}` (surfaces that see each other). Reference: "
                  f"{ref['description']} ({ref['seconds']:.3g} s, {ref['rays']:,} rays; mean "
                  f"square {ref['mean_square']:.3g}). Same jitter as the settings, so the "
                  "error is the interreflection estimate's alone; a setting's paths are the "
                  "first of the reference's (per-path random streams), which makes the "
                  "measured variance term smaller by the fraction paths / reference paths.", ""]
        front = pareto(inter)
        parts.append(group_table(inter, ref, inter))
        direct = [r for r in inter if r["traced"]["bounces"] == 0]
        if direct:
            parts += [f"Leaving interreflection out costs an MSE of {direct[0]['mse']:.3g}, "
                      f"{direct[0]['mse'] / ref['mean_square']:.3g} of the images' mean "
                      "square.", ""]
        series = []
        for b in sorted({r["traced"]["bounces"] for r in inter}):
            g = [r for r in inter if r["traced"]["bounces"] == b]
            label = f"{b} bounce{'' if b == 1 else 's'}"
            if b > 0:
                label += ", paths " + ", ".join(str(r["traced"]["samples"]) for r in g)
            series.append({"title": label, "style": "points",
                           "points": [(r["seconds"], r["mse"]) for r in g]})
        series.append({"title": "Pareto front", "style": "lines",
                       "points": [(r["seconds"], r["mse"]) for r in front]})
        plot(ctx.img / "synthesis_interreflection.png", series, "trace wall time [s] (log)",
             "RGB MSE against the reference (log)",
             f"{scene}: bounces x paths, {len(views)} views x 81 lights", logx=True, logy=True)
        parts += [image("img/synthesis_interreflection.png",
                        "Error against trace time with interreflection; Pareto front as a line"),
                  f"Pareto front (wall time): {front_text(front)}. Off the front: "
                  f"{dominated_text(inter, front)}", ""]

    parts += [
        "The thesis measures no synthesis error: it renders its images by per-pixel relief "
        "mapping (section 3.1; no supersampling is described) and leaves interreflection out "
        "on purpose, so that the BTF stays consistent with the relief renderer it hands over "
        "to at close range. The sweep shows what the ray tracer buys for each second "
        "instead.", ""]

    # --- table 5.1 --------------------------------------------------------------------
    thesis = ctx.thesis.get("table_5_1_preprocessing_seconds")
    if not thesis:
        raise ReportError("thesis-figures.json has no table_5_1_preprocessing_seconds")
    st = stats["settings"]
    rows51, ours_sum = [], 0.0
    for key, what, get in STEPS:
        try:
            ours = float(get(stats))
        except (KeyError, TypeError):
            raise ReportError(f"btf-synth --stats has no figure for table 5.1 step {key}") from None
        ours_sum += ours
        rows51.append([key, what, float(thesis[key]), ours, ratio(float(thesis[key]), ours)])
    thesis_sum = sum(float(thesis[k]) for k, _, _ in STEPS)
    rows51.append(["sum", "the six steps", thesis_sum, ours_sum, ratio(thesis_sum, ours_sum)])
    components = "/".join(str(c) for c in stats["package"]["components"]["requested"])
    overrides = read_json(results / "table_5_1_overrides.json")
    fit = stats["package"]["compress"].get("mean_fit", {})
    parts += [
        "### Preprocessing times (table 5.1)", "",
        "One run, `btf-synth scenes/stones.json -o stones.btf.exr --stats S.json "
        + " ".join(f"--set {o}" for o in overrides) + "`: "
        f"R = {st['resolution']}, {st['spp']} spp, {components} components, mean fitted, "
        f"threads: {stats['threads']}, everything in memory. The thesis: "
        f"{ctx.thesis.get('machine', 'its machine')}; its steps are separate programs that "
        "exchange files, and it names file IO as the limit for most of them (5.1.1).", "",
        table(["step (thesis)", "ours", "thesis [s]", "ours [s]", "thesis / ours"], rows51),
        f"Our whole run, with scene generation, the error pass and writing the package: "
        f"{stats['seconds']['total']:.3g} s wall. The sum counts the relief map, which runs "
        "beside the PCA, so it can exceed the run's wall time. The fit starts from the best "
        "of a shininess grid with the linear parameters solved exactly, so Levenberg-Marquardt "
        f"stops after {fit.get('evaluations', '-')} evaluations ({fit.get('status', '-')}).",
        ""]
    return "\n".join(parts)
