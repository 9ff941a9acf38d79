"""Compression accuracy against cost (thesis 5.3): component presets and border modes as
RGB MSE against package size and PCA time, the mean encodings direct and fitted (5.3.2,
fig. 5.4), and the thesis's table 5.4 and fig. 5.3 with our figures beside theirs.

run() calls bench-components once (it traces each scene, then compresses and packs it once
per setting; bench/components.cpp says how each figure is measured) and keeps its JSON;
section() reads it and joins the thesis's figures from ctx.thesis.
"""

from __future__ import annotations

from common import (ReportError, add_to_json, fmt, image, plot, preset_name, read_json,
                    run_cmd, table)

NAME = "compression"

# Our scene files against the thesis's surface names (table 5.4).
THESIS_SURFACE = {"stones": "Stones", "islands": "British Isles", "objects": "Objects",
                  "text": "Text", "anisotropic": "Anisotropic"}
# Our border modes against the thesis's labels in fig. 5.3.
THESIS_BORDER = {"none": "NoBorder", "black": "Black", "average": "Average",
                 "impute-2": "2PCA", "impute-3": "3PCA"}
CHANNELS = ["Y", "Cb", "Cr"]


def settings(small: bool) -> dict:
    if small:
        # One scene at R = 16 on a 64^2 field: seconds on one core, every code path once.
        return {"resolution": 16, "height_size": 64, "scenes": ["stones"],
                "presets": ["4,1,1", "16,4,4"], "borders": ["none", "average", "impute-2"],
                "border_presets": ["4,1,1", "16,4,4"]}
    # The thesis's R = 64 and 512^2 fields; its five presets plus 32/8/8, all five border
    # modes on stones at three presets (fig. 5.3's two among them). About 4 minutes on 2
    # otherwise idle cores.
    return {"resolution": 64, "height_size": 512,
            "scenes": ["stones", "islands", "objects", "text", "anisotropic"],
            "presets": ["4,1,1", "8,2,2", "12,3,3", "16,4,4", "20,8,8", "32,8,8"],
            "borders": ["none", "black", "average", "impute-2", "impute-3"],
            "border_presets": ["4,1,1", "8,2,2", "16,4,4"]}


def run(ctx) -> None:
    s = settings(ctx.small)
    out = ctx.section_results(NAME) / "components.json"
    seconds = run_cmd([ctx.bin / "bench-components", "--resolution", s["resolution"],
                       "--spp", 1, "--height-size", s["height_size"],
                       "--scenes", ",".join(s["scenes"]), "--presets", ";".join(s["presets"]),
                       "--borders", ",".join(s["borders"]),
                       "--border-presets", ";".join(s["border_presets"]), "--sweep-scene", "stones",
                       "--threads", ctx.threads, "-o", out], ctx.log)
    add_to_json(out, {"wall_seconds": seconds})


def section(ctx) -> str:
    data = read_json(ctx.section_results(NAME) / "components.json")
    st = data["settings"]
    scenes = {s["name"]: s for s in data["scenes"]}
    if "stones" not in scenes:
        raise ReportError("compression: no stones runs in components.json")
    stones = scenes["stones"]
    t54 = ctx.thesis["table_5_4_mse_by_components"]
    thesis_presets = t54["components"]
    parts = ["## Compression: accuracy against cost (thesis 5.3)", ""]
    parts.append(
        f"`bench-components` traced each surface once (R = {st['resolution']}, "
        f"{st['spp']} spp, {st['height_size']}^2 height map) and compressed it once per "
        f"setting ({fmt(data['wall_seconds'])} s for everything). Errors are MSE over covered "
        "pixels of the full reconstruction against the traced images, per Y/Cb/Cr as in "
        "table 5.4 and over RGB as in fig. 5.3. Our surfaces are procedural analogues of the "
        "thesis's and our images linear, unclipped radiance (the thesis's were 8-bit), so "
        "compare trends, not values.\n")

    # Table 5.4: ours beside the thesis's, border average, mean direct.
    presets = [r["components"] for r in stones["runs"] if r["border"] == "average"]
    columns = ["surface", "channel"]
    for p in presets:
        name = preset_name(p)
        columns += [f"{name} ours"] + ([f"{name} thesis"] if name in thesis_presets else [])
    rows = []
    for name, scene in scenes.items():
        surface = THESIS_SURFACE.get(name)
        runs = {preset_name(r["components"]): r for r in scene["runs"] if r["border"] == "average"}
        for c in CHANNELS:
            row = [surface or name if c == "Y" else "", c]
            for p in presets:
                key = preset_name(p)
                row.append(runs[key]["image_mse"][c] if key in runs else None)
                if key in thesis_presets:
                    row.append(t54[surface][c][thesis_presets.index(key)] if surface else None)
            rows.append(row)
    parts += ["### Error by components (table 5.4)", "",
              "MSE of the reconstructed Y, Cb, Cr images, border average:", "",
              table(columns, rows)]
    parts += ["Scale of our data (mean square of the traced images over covered pixels; "
              "the thesis's 8-bit images stayed below 1) and the time to trace each surface:", "",
              table(["surface", "Y", "Cb", "Cr", "trace [s]"],
                    [[THESIS_SURFACE.get(n, n)] + [s["mean_square"][c] for c in CHANNELS]
                     + [s["trace_seconds"]] for n, s in scenes.items()])]

    # Fig. 5.3: border modes on stones.
    f53 = ctx.thesis["figure_5_3_stones_rgb_mse_by_border_mode"]
    borders = list(dict.fromkeys(r["border"] for r in stones["runs"]))
    by = {(r["border"], preset_name(r["components"])): r for r in stones["runs"]}
    # The presets every border mode ran at.
    border_presets = [p for p in presets
                      if all((b, preset_name(p)) in by for b in borders)]
    columns = ["border"]
    for p in border_presets:
        name = preset_name(p)
        columns += [f"{name} ours"] + ([f"{name} thesis"] if name in f53 else [])
    rows = []
    for b in borders:
        row = [b + (f" ({THESIS_BORDER[b]})" if b in THESIS_BORDER else "")]
        for p in border_presets:
            name = preset_name(p)
            row.append(by[(b, name)]["rgb_mse"] if (b, name) in by else None)
            if name in f53:
                row.append(f53[name].get(THESIS_BORDER.get(b)))
        rows.append(row)
    parts += ["### Border modes (fig. 5.3)", "", "Stones, RGB MSE by border mode:", "",
              table(columns, rows)]

    # Cost: size and PCA time of every stones run.
    rows = []
    for r in stones["runs"]:
        pk = r["package"]
        rows.append([preset_name(r["components"]), r["border"], r["rgb_mse"],
                     r.get("rgb_mse_fitted_mean"), pk["btf_bytes"], pk["bytes"],
                     pk["file_bytes"], r["seconds"]["pca"], r["seconds"]["total"]])
    parts += ["### Cost of each setting", "",
              "Stones: RGB MSE with the direct and the fitted mean, the BTF's textures (eigen + "
              "weight + mean, 32-bit float as uploaded), the whole package as uploaded and as "
              "the zip-compressed file (direct mean; the fit adds a 4 x 1 part), PCA and "
              "total compression time:", "",
              table(["preset", "border", "RGB MSE", "RGB MSE fit", "BTF bytes", "package bytes",
                     "file bytes", "PCA [s]", "compress [s]"], rows)]

    series_size, series_time = [], []
    for b in borders:
        runs = [r for r in stones["runs"] if r["border"] == b]
        series_size.append({"title": b, "style": "linespoints",
                            "points": [(r["package"]["btf_bytes"] / 1e6, r["rgb_mse"]) for r in runs]})
        series_time.append({"title": b, "style": "linespoints",
                            "points": [(r["seconds"]["pca"], r["rgb_mse"]) for r in runs]})
    fitted = [r for r in stones["runs"] if r["border"] == "average" and "rgb_mse_fitted_mean" in r]
    if fitted:
        series_size.append({"title": "average, fitted mean", "style": "linespoints",
                            "points": [(r["package"]["btf_bytes"] / 1e6, r["rgb_mse_fitted_mean"])
                                       for r in fitted]})
    plot(ctx.img / "compression_mse_size.png", series_size, "BTF textures [MB, as uploaded]",
         "RGB MSE", "Stones: error against package size")
    plot(ctx.img / "compression_mse_pca_time.png", series_time, "PCA time [s]", "RGB MSE",
         "Stones: error against PCA time")
    parts += [image("img/compression_mse_size.png",
                    "Stones, RGB MSE against the size of the BTF textures, one line per border "
                    "mode (presets left to right)"),
              image("img/compression_mse_pca_time.png",
                    "Stones, RGB MSE against PCA time (impute-N runs N PCA passes)")]

    # 5.3.2 / fig. 5.4: the mean encodings.
    mean = ctx.thesis["section_5_3_2_stones_mse_16_4_4_by_mean_encoding"]
    ref = by.get(("average", "16/4/4")) or (fitted[-1] if fitted else None)
    if ref is None or "rgb_mse_fitted_mean" not in ref:
        raise ReportError("compression: no stones run with border average and a fitted mean")
    at = preset_name(ref["components"])
    parts += ["### Mean encoding (5.3.2, fig. 5.4)", "",
              f"Stones at {at}, border average, RGB MSE (thesis at 16/4/4):", "",
              table(["mean", "ours", "thesis"],
                    [["direct", ref["rgb_mse"], mean["direct mean vector"]],
                     ["fitted Blinn-Phong", ref["rgb_mse_fitted_mean"], mean["fitted Blinn-Phong"]]])]
    fit = ref["mean_fit"]
    parts.append(f"The Blinn-Phong fit against the direct mean ABRDF: MSE Y {fmt(fit['mse']['Y'])}, "
                 f"Cb {fmt(fit['mse']['Cb'])}, Cr {fmt(fit['mse']['Cr'])} (Levenberg-Marquardt "
                 f"stopped on {fit['status']} after {fit['evaluations']} evaluations, "
                 f"{fmt(ref['seconds']['fit'])} s).\n")
    curves = stones.get("mean_curves")
    if curves:
        series = []
        for v in curves["views"]:
            label = f"view {v['theta_deg']:.0f},{v['phi_deg']:.0f}"
            series.append({"title": label + " direct", "style": "lines",
                           "points": [(l["light"], l["direct_y"]) for l in v["lights"]]})
            series.append({"title": label + " fit", "style": "points",
                           "points": [(l["light"], l["fit_y"]) for l in v["lights"]]})
        plot(ctx.img / "compression_mean_fit.png", series, "light index (theta-major, 0..80)",
             "mean ABRDF, Y", "Stones: mean ABRDF and its Blinn-Phong fit (fig. 5.4)")
        parts.append(image("img/compression_mean_fit.png",
                           "Stones: the mean ABRDF (Y) of the Gaussian level for three views "
                           "over the 81 lights, direct (lines) and fitted Blinn-Phong (points)"))
    return "\n".join(parts)
