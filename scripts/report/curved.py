"""Curved base surfaces (thesis 4.3, 5.5, fig. 5.7): the curved relief renderer (bent rays,
algorithm 5) against the Embree ground truth of the displaced torus, and the inconsistency
between the BTF and the curved relief it blends with, for the thesis's BTF lookup (at the
ray's entry, in the entry's tangent frame) and the lookup at the relief hit.

run() synthesizes scenes/torus.json with btf-synth and hands the package to bench-gl_curved
(bench/gl_curved.cpp says what it renders and compares), keeping its JSON and EXR images;
section() turns them into tables, a plot and image strips.
"""

from __future__ import annotations

import math

from common import (ReportError, add_to_json, fmt, gl_env, image, montage, plot, read_json,
                    run_cmd, table)

NAME = "curved"
LOOKUPS = [("thesis", "thesis: entry point, entry frame"),
           ("hit_frame", "entry point, hit frame"),
           ("hit", "hit point, hit frame (default)")]
SHORT = {"thesis": "thesis lookup", "hit_frame": "hit frame", "hit": "hit lookup"}


def settings(small: bool) -> dict:
    if small:
        # R = 16 on a 32^2 field, 64^2 images with 2 x 2 samples: every path once, seconds.
        return {"overrides": ["btf.resolution=16", "height.size=32", "btf.spp=1"],
                "size": 64, "ss": 2, "views": [30, 70]}
    # The scene as it is (R = 32, 128^2 field, 4 spp); 192^2 images, 4 x 4 samples per pixel.
    return {"overrides": [], "size": 192, "ss": 4, "views": [20, 45, 65, 80]}


def run(ctx) -> None:
    s = settings(ctx.small)
    results = ctx.section_results(NAME)
    scene = ctx.root / "scenes" / "torus.json"
    package = results / "torus.btf.exr"
    sets = [a for o in s["overrides"] for a in ("--set", o)]
    synth_seconds = run_cmd([ctx.bin / "btf-synth", scene, "-o", package, "-q",
                             "--threads", ctx.threads] + sets, ctx.log)
    bench_seconds = run_cmd([ctx.bin / "bench-gl_curved", scene, package, "-o", results,
                             "--size", s["size"], "--ss", s["ss"],
                             "--views", ",".join(str(v) for v in s["views"])] + sets,
                            ctx.log, env=gl_env(ctx))
    add_to_json(results / "curved.json",
                {"synth_seconds": synth_seconds, "bench_seconds": bench_seconds})


def rel_rmse(mse: float, mean: float) -> float:
    """RMSE relative to the mean radiance of the compared pixels."""
    if mean <= 0:
        raise ReportError("curved: no covered pixels to compare (mean radiance 0)")
    return math.sqrt(mse) / mean


def mean_of(values: list[float]) -> float:
    return sum(values) / len(values)


def command(d: dict) -> str:
    """The bench command line of the run, as a reader would type it."""
    views = ",".join(f"{float(v['theta']):g}" for v in d["views"])
    sets = "".join(f" --set {o}" for o in d["overrides"])
    return (f"bench-gl_curved scenes/torus.json torus.btf.exr -o DIR --size {d['size']} "
            f"--ss {d['ss']} --views {views}{sets}")


def section(ctx) -> str:
    results = ctx.section_results(NAME)
    d = read_json(results / "curved.json")
    views = d["views"]
    if not views:
        raise ReportError("curved: the run holds no views")
    img = ctx.img
    out = []
    out.append("## Curved base surfaces (thesis 4.3, 5.5, fig. 5.7)\n")
    out.append(
        f"`scenes/torus.json` ({fmt(float(d['repeat'][0]))} tiles around the axis, "
        f"{fmt(float(d['repeat'][1]))} around the tube; BTF R = {d['resolution']}), "
        f"orbit views at azimuth {fmt(float(d['phi']))} degrees, world light {d['light']}, "
        f"{d['size']}x{d['size']} pixels, camera distance {fmt(d['distance'])} (lod 0 at the "
        f"centre for a tile of the mean size, {fmt(d['height_scale'])} world units). References "
        f"take {d['ss']}x{d['ss']} samples per pixel (Embree: pixel-centred samples; GL relief: "
        f"rendered {d['ss']} times larger and box-filtered). Errors are RGB MSE over the pixels "
        f"every compared image covers fully; \"blurred\" compares means of {d['blur_block']}x{d['blur_block']} pixel blocks (the "
        f"illumination-level difference of fig. 5.7, without pixel-level detail); relative "
        f"RMSE = sqrt(MSE) / mean radiance. Reproduce: `scripts/report.sh --sections curved`, "
        f"which runs `{command(d)}`.\n")

    # 1. The curved relief renderer against the ground truth.
    out.append("### Curved relief (algorithm 5) against Embree\n")
    out.append(
        f"The bent rays march in tangent space with constant steps (at most "
        f"{fmt(float(d['step_texels']))} relief texels along u or v, depth / "
        f"{d['height_steps']} along h) and a {d['binary_steps']}-step binary search of the last "
        f"step. "
        f"The rasterized shell sits {fmt(d['shell_margin'])} world units above the volume "
        f"({fmt(100 * d['shell_margin'] / d['volume_thickness'])}% of its thickness) so that "
        f"its flat triangles enclose it. "
        "\"Scaling at height\" scales the tangent / bi-tangent factors with the ray's height "
        "by the base's normal curvatures, s (1 + k_n k h), the correction thesis 5.5 says "
        "algorithm 5 lacks; \"algorithm 5\" keeps the base's factors.\n")
    rows = []
    for v in views:
        m = v["mean_radiance"]
        rows.append([fmt(float(v["theta"])), v["relief_vs_embree"]["mse"],
                     rel_rmse(v["relief_vs_embree"]["mse"], m),
                     v["relief_alg5_vs_embree"]["mse"],
                     rel_rmse(v["relief_alg5_vs_embree"]["mse"], m),
                     v["coverage_disagreement"], v["coverage_disagreement_alg5"]])
    out.append(table(["view theta", "MSE, scaling at height", "rel. RMSE", "MSE, algorithm 5",
                      "rel. RMSE", "coverage disagreement", "coverage disagreement, alg. 5"],
                     rows))
    ratio = mean_of([v["relief_alg5_vs_embree"]["mse"] / max(v["relief_vs_embree"]["mse"], 1e-30)
                     for v in views])
    out.append(f"\nScaling the factors with the height lowers the MSE against Embree "
               f"{fmt(ratio)} times on average over the views. Coverage disagreement: the "
               f"fraction of pixels whose coverage differs by more than half.\n")

    # 2. The inconsistency between the BTF and the curved relief.
    out.append("### BTF against the curved relief (fig. 5.7)\n")
    out.append(
        "Thesis 5.5 finds the BTF \"considerably different\" from the curved relief it blends "
        "with, for two reasons: the bent ray meets the height field elsewhere than the flat ray "
        "the BTF was made with, and one tangent frame (entry or hit) must carry view and light "
        "into the BTF. The *flat reference* of a lookup is what an exact BTF (no compression, "
        "no filtering) would return for it: the flat volume relief-mapped along the lookup's "
        "view from the point it projects to, under its light. So flat reference vs curved "
        "relief is the curvature's part of the inconsistency, BTF vs flat reference the BTF's "
        "own approximation, and the flat baseline the same BTF against relief on the flat tiled "
        f"volume (a {d['flat_repeat']} x {d['flat_repeat']} tile patch at the distance of lod 0). "
        f"BTF: {d['interp']} interpolation, lod from the distance.\n")
    rows = []
    for v in views:
        m = v["mean_radiance"]
        for key, label in LOOKUPS:
            b = v["btf"][key]
            rows.append([fmt(float(v["theta"])), label,
                         b["flat_reference_vs_relief"]["mse"],
                         b["flat_reference_vs_relief"]["mse_blur"],
                         rel_rmse(b["flat_reference_vs_relief"]["mse"], m),
                         b["vs_relief"]["mse"], b["vs_relief"]["mse_blur"],
                         b["vs_flat_reference"]["mse"], b["vs_relief"]["bias"]])
        rows.append([fmt(float(v["theta"])), "flat baseline (plane, same BTF)", "-", "-", "-",
                     v["flat_btf_vs_relief"]["mse"], v["flat_btf_vs_relief"]["mse_blur"], "-",
                     v["flat_btf_vs_relief"]["bias"]])
    out.append(table(["view theta", "lookup", "curvature part: MSE", "blurred", "rel. RMSE",
                      "BTF vs curved relief: MSE", "blurred", "BTF vs flat reference",
                      "BTF mean bias"], rows))

    def gain(metric: str, part: str, lookup: str = "hit") -> float:
        """Mean over views of 1 - lookup / thesis for one metric."""
        return mean_of([1.0 - v["btf"][lookup][part][metric] / v["btf"]["thesis"][part][metric]
                        for v in views])

    out.append(
        f"\nLooking the BTF up at the hit (its rectified projection, in the hit's frame) "
        f"instead of at the entry lowers the curvature's part of the inconsistency by "
        f"{fmt(100 * gain('mse', 'flat_reference_vs_relief'))}% (blurred: "
        f"{fmt(100 * gain('mse_blur', 'flat_reference_vs_relief'))}%) on average over the "
        f"views, and the whole BTF-to-relief MSE by {fmt(100 * gain('mse', 'vs_relief'))}% "
        f"(blurred: {fmt(100 * gain('mse_blur', 'vs_relief'))}%): on this torus the BTF's own "
        f"approximation error (BTF vs flat reference), which the flat baseline shows too, is "
        f"the larger part. The hit's frame alone (lookup still at the entry) lowers the "
        f"curvature's part by {fmt(100 * gain('mse', 'flat_reference_vs_relief', 'hit_frame'))}"
        f"%.\n")

    series = []
    for key, _ in LOOKUPS:
        series.append({"title": "curvature part, " + SHORT[key], "style": "linespoints",
                       "points": [(v["theta"], v["btf"][key]["flat_reference_vs_relief"]["mse"])
                                  for v in views]})
    series.append({"title": "BTF, thesis lookup", "style": "linespoints",
                   "points": [(v["theta"], v["btf"]["thesis"]["vs_relief"]["mse"])
                              for v in views]})
    series.append({"title": "BTF, hit lookup", "style": "linespoints",
                   "points": [(v["theta"], v["btf"]["hit"]["vs_relief"]["mse"]) for v in views]})
    series.append({"title": "flat baseline BTF", "style": "linespoints",
                   "points": [(v["theta"], v["flat_btf_vs_relief"]["mse"]) for v in views]})
    plot(img / "curved_inconsistency.png", series, "view theta (degrees)", "RGB MSE",
         "Torus: BTF / flat reference against the curved relief", logy=True)
    out.append(image("img/curved_inconsistency.png",
                     "MSE against the curved relief by view: the curvature's part (flat reference) "
                     "for each lookup, the whole BTF for two, and the same BTF against relief "
                     "on the flat volume"))

    # 3. Pictures.
    pics = results / "images"
    montage(img / "curved_maps.png",
            [pics / "normal_map.png", pics / "tangent_map.png", pics / "scale_map.png"],
            height=96)
    out.append(image("img/curved_maps.png",
                     "Fig. 4.4: the torus's normal map, tangent map (RGB = 0.5 + 0.5 xyz) and "
                     "scaling factors (R = s_u, G = s_v), rendered in texture space; u to the "
                     "right (around the axis), v up (around the tube)"))
    montage(img / "curved_views.png",
            [pics / "embree.exr", pics / "relief.exr", pics / "relief_alg5.exr",
             pics / "flat_reference_thesis.exr", pics / "flat_reference_hit.exr",
             pics / "btf_thesis.exr", pics / "btf_hit.exr"], height=192)
    out.append(image("img/curved_views.png",
                     f"View theta {fmt(float(d['image_view']))}: Embree, curved relief "
                     f"(scaling at height), curved relief (algorithm 5), flat reference of the "
                     f"thesis's lookup, flat reference of the hit lookup, BTF with the thesis's "
                     f"lookup, BTF with the hit lookup"))
    for key in ("thesis", "hit"):
        names = [pics / f"mixed_{key}_{b:+.1f}.exr" for b in d["strip_bias"]]
        montage(img / f"curved_mixed_{key}.png", names, height=192)
    biases = ", ".join(fmt(float(b)) for b in d["strip_bias"])
    out.append(image("img/curved_mixed_thesis.png",
                     f"Fig. 5.7: the mixed renderer with the thesis's lookup, lod bias {biases} "
                     f"(relief, blend, BTF, coarser BTF: as if the torus moved away)"))
    out.append(image("img/curved_mixed_hit.png",
                     f"The same with the BTF looked up at the hit, lod bias {biases}"))

    ms = d["frame_ms"]
    out.append(table(["frame time (llvmpipe, median of 3)", "relief", "BTF thesis lookup",
                      "BTF hit frame", "BTF hit lookup"],
                     [[f"{d['size']}x{d['size']} ms", ms["relief"], ms["thesis"],
                       ms["hit_frame"], ms["hit"]]]))
    out.append(f"\nThe hit lookup adds the binary search to BTF mode. Run: btf-synth "
               f"{fmt(d['synth_seconds'])} s, bench {fmt(d['bench_seconds'])} s "
               f"(Embree {fmt(d['seconds']['embree'])} s, GL {fmt(d['seconds']['gl'])} s).\n")
    return "\n".join(out)
