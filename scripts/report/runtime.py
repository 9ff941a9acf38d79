"""Runtime accuracy against frame time (thesis 5.2, 5.4): the BTF renderer's interpolation
modes and component presets and the relief renderer's step counts, as error against
Embree and frame time; the thesis's table 5.2 (fps) and table 5.3 (texture bytes) with our
figures beside theirs.

run() calls bench-gl_runtime_sweep once (it traces and compresses the scene in memory,
renders every view/light pair with each setting in the synthesizer's rectified framing,
compares with Embree and times frames; bench/gl_runtime_sweep.cpp says how) and keeps its
JSON; section() reads it and joins the thesis's figures from ctx.thesis.
"""

from __future__ import annotations

from common import (ReportError, add_to_json, fmt, gl_env, image, plot, preset_name, read_json,
                    run_cmd, table)

NAME = "runtime"

# Our interpolation modes against the rows of thesis table 5.2.
THESIS_INTERP = {"full": "full interpolation", "mean": "interpolate mean only",
                 "fit": "use fitted mean model"}
# Our texture parts against the rows of thesis table 5.3 (key prefix, index into a list row).
THESIS_TEXTURE = {"relief": ("relief map", None), "ambient": ("ambient, diffuse, specular", 0),
                  "diffuse": ("ambient, diffuse, specular", 1),
                  "specular": ("ambient, diffuse, specular", 2), "eigen": ("eigen map", None),
                  "weight": ("weight map", None), "mean": ("mean vector", None),
                  "index": ("index map", None), "projection": ("projection map", None)}


def settings(small: bool) -> dict:
    if small:
        # R = 16 on a 64^2 field, small frames: seconds on one core, every code path once.
        return {"resolution": 16, "height_size": 64, "size": "256x192", "frames": 1, "rounds": 1,
                "presets": ["16,4,4", "4,1,1"], "steps": ["16", "64", "1024"]}
    return {"resolution": 64, "height_size": 512, "size": "1024x768", "frames": 2, "rounds": 3,
            "presets": ["16,4,4", "8,2,2", "4,1,1"],
            "steps": ["16", "32", "64", "128", "256", "1024"]}


def run(ctx) -> None:
    s = settings(ctx.small)
    out = ctx.section_results(NAME) / "runtime.json"
    seconds = run_cmd([ctx.bin / "bench-gl_runtime_sweep", "--scene", "stones",
                       "--resolution", s["resolution"], "--height-size", s["height_size"],
                       "--size", s["size"], "--frames", s["frames"], "--rounds", s["rounds"],
                       "--presets", ";".join(s["presets"]), "--steps", ",".join(s["steps"]),
                       "--threads", ctx.threads, "-o", out], ctx.log, env=gl_env(ctx))
    add_to_json(out, {"wall_seconds": seconds})


def angles(pair) -> str:
    """THETA,PHI in degrees as the command lines write them."""
    return ",".join(f"{float(a):g}" for a in pair)


def label(config: dict) -> str:
    if config["kind"] == "relief":
        return f"relief {config['steps']} steps"
    return f"BTF {config['interpolation']} {preset_name(config['components'])}"


def section(ctx) -> str:
    data = read_json(ctx.section_results(NAME) / "runtime.json")
    st = data["settings"]
    configs = data["configs"]
    if not configs:
        raise ReportError("runtime: no configurations in runtime.json")
    width, height = st["size"]
    renderer = data["renderer"]
    cpu = "llvmpipe" in renderer.lower()
    parts = ["## Runtime: accuracy against frame time (thesis 5.2, 5.4)", ""]
    pairs = data["pairs"]
    on = sum(1 for p in pairs if p["set"] == "on")
    parts.append(
        f"`bench-gl_runtime_sweep` traced {st['scene']} (R = {st['resolution']}, 1 spp, "
        f"{st['height_size']}^2 height map), compressed it at "
        f"{preset_name(st['package_components'])} with the fitted mean as well as the direct "
        f"one, and rendered {len(pairs)} view/light pairs with every setting: {on} with both "
        f"directions in the set of 81 (only the compression errs) and {len(pairs) - on} with "
        "both between them (the interpolation matters too). Error: MSE over RGB and the pixels "
        "both renderers cover, GL in the synthesizer's rectified framing at R x R (lod 0) "
        "against the Embree tracer at the same pixel centres, averaged over the pairs. Frame "
        f"time: the median over {st['rounds']} interleaved rounds (every setting once per "
        f"round) of the median of {st['frames']} frames, at {width}x{height}, orbit camera at view "
        f"{angles(st['view'])}, light {angles(st['light'])} (degrees), each frame ended by "
        f"glFinish, on **{renderer}**"
        + (" - a CPU rasterizer, so absolute times are far from the thesis's GPU and only "
           "the ratios between rows compare" if cpu else "") + f". The whole sweep took "
        f"{fmt(data['wall_seconds'])} s.\n")

    rows = []
    for c in configs:
        e = c["error"]
        rows.append([label(c), e["on"]["mse"] if e["on"]["pairs"] else None,
                     e["between"]["mse"] if e["between"]["pairs"] else None,
                     e["all"]["coverage_agreement"], c["timing"]["median_ms"],
                     c["timing"]["min_ms"], 1000.0 / c["timing"]["median_ms"]])
    floor = data["package_reconstruction"]["on"]
    rows.append([f"package on the CPU, {preset_name(st['package_components'])} (floor)",
                 floor["mse"], None, floor["coverage_agreement"], None, None, None])
    parts += ["### Every setting", "",
              "The last row is the package's own CPU reconstruction (all its components) "
              "against the same Embree images: the compression error alone, the floor under "
              "every BTF row on the set. Frame times: the median as above and the fastest "
              "single frame (the machine is shared, so the fastest is the least disturbed); "
              "fps from the median.",
              "", table(["setting", "MSE on the set", "MSE between", "coverage agreement",
                         "median frame [ms]", "fastest frame [ms]", "fps"], rows)]

    series = {}
    for c in configs:
        key = label(c).rsplit(" ", 1)[0] if c["kind"] == "btf" else "relief (steps)"
        mse = c["error"]["all"]["mse"]
        if mse <= 0:
            raise ReportError(f"runtime: {label(c)} has error {mse}, which a log axis cannot show")
        series.setdefault(key, []).append((c["timing"]["median_ms"], mse))
    plot(ctx.img / "runtime_error_frame_time.png",
         [{"title": k, "style": "linespoints", "points": sorted(v)} for k, v in series.items()],
         f"frame time [ms] at {width}x{height}", "MSE against Embree",
         f"{st['scene']}: error against frame time ({renderer.split(' (')[0]})", logy=True)
    parts.append(image("img/runtime_error_frame_time.png",
                       "Error against Embree over all pairs vs frame time: BTF interpolations "
                       "over the component presets, relief over its step counts"))

    # Table 5.2.
    fps = ctx.thesis["table_5_2_fps_1024x768_lod0"]
    btf = {(c["interpolation"], preset_name(c["components"])): c for c in configs
           if c["kind"] == "btf"}
    base = btf.get(("full", "16/4/4"))
    rows = []
    for interp, thesis_row in THESIS_INTERP.items():
        for preset, thesis_fps in fps[thesis_row].items():
            c = btf.get((interp, preset))
            if c is None:
                continue
            ours = 1000.0 / c["timing"]["median_ms"]
            rows.append([interp, preset, c["timing"]["median_ms"], ours, thesis_fps,
                         base["timing"]["median_ms"] / c["timing"]["median_ms"] if base else None,
                         thesis_fps / fps["full interpolation"]["16/4/4"]])
    parts += ["### Frame rate (table 5.2)", "",
              f"BTF renderer at lod 0, {width}x{height}. The last two columns are speed-ups "
              "over full interpolation at 16/4/4, ours measured in the same run:", "",
              table(["interpolation", "preset", "ours [ms]", "ours fps", "thesis fps",
                     "ours vs full 16/4/4", "thesis vs full 16/4/4"], rows)]

    # Table 5.3.
    t53 = ctx.thesis["table_5_3_texture_bytes_16_4_4"]
    textures = data["textures"]
    rows = []
    for t in textures["textures"]:
        thesis_label, thesis_bytes = None, None
        if t["name"] in THESIS_TEXTURE:
            prefix, index = THESIS_TEXTURE[t["name"]]
            for key, value in t53.items():
                if key.startswith(prefix):
                    thesis_label, thesis_bytes = key, value if index is None else value[index]
        levels = t.get("levels", 1)
        shape = f"{t['width']}x{t['height']} x {t['channels']} float" + (
            f", {levels} mip levels" if levels > 1 else "")
        rows.append([t["name"], shape,
                     t["bytes"], thesis_label, thesis_bytes])
    rows.append(["total", "", textures["total_bytes"], "total", t53["total"]])
    parts += ["### Texture sizes (table 5.3)", "",
              f"GPU memory of the package's textures ({preset_name(st['package_components'])}, "
              f"{st['height_size']}^2 height map; every texture 32-bit float as stored, where "
              "the thesis used bytes for the relief and colour maps, with its mip chain where "
              "it has one; our index map is two textures, the nearest directions and their "
              "weights):", "",
              table(["texture", "ours", "ours bytes", "thesis", "thesis bytes"], rows),
              f"Ours / thesis total: {fmt(textures['total_bytes'] / t53['total'])}.\n"]
    return "\n".join(parts)
