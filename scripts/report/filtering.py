"""Filtering correctness, the point of the method (thesis 5.1, figs. 5.1 and 5.2): each
scene rendered small, N = R / 2^lod pixels across in the synthesizer's rectified framing, by
(a) Embree with many samples per pixel, box-filtered by coverage (the truth), (b) the BTF
renderer at that lod, (c) the relief renderer with mipmapped Ta/Td/Ts and (d) without; each
one's RGB MSE against (a). bench/eval/filtering.h says what exactly is compared and why it is
fair; bench/gl_filtering.cpp runs it.

run() calls bench-gl_filtering once per scene (it synthesizes the scene's package in
process, then compares) and keeps its filtering.json and PNG strips; section() turns them
into a table per scene, a plot of error against lod and the strips, and computes whether the
target holds on stones ((b) <= (c) / 3 at every lod >= 2).
"""

from __future__ import annotations

import json
import shutil

from common import ReportError, image, plot, read_json, run_cmd, table

NAME = "filtering"
METHODS = [("btf", "(b) BTF"), ("relief-mipmap", "(c) relief, mipmapped textures"),
           ("relief-none", "(d) relief, no mipmaps")]
TARGET_SCENE = "stones"


def settings(small: bool) -> dict:
    if small:
        # stones at R = 16 on a 64^2 field, 1 spp, two pairs: every code path in seconds.
        return {"scenes": ["stones"],
                "set": ["btf.resolution=16", "btf.spp=1", "height.size=64"],
                "lods": "1,2", "truth_scale": 2, "truth_spp": 4,
                "pairs": "0,0:34,60;25,45:60,200", "panel": 64}
    # The scenes as their files say (stones: R = 64, 4 spp, 512^2); the five of fig. 5.1.
    return {"scenes": ["stones", "islands", "objects", "text", "anisotropic"], "set": [],
            "lods": "1,2,3,4", "truth_scale": 4, "truth_spp": 16, "pairs": None, "panel": 128}


def run(ctx) -> None:
    s = settings(ctx.small)
    results = ctx.section_results(NAME)
    walls = {}
    for scene in s["scenes"]:
        out = results / scene
        if out.exists():
            shutil.rmtree(out)
        args = [ctx.bin / "bench-gl_filtering", ctx.root / "scenes" / f"{scene}.json", "-o", out,
                "--lods", s["lods"], "--truth-scale", s["truth_scale"],
                "--truth-spp", s["truth_spp"], "--panel", s["panel"],
                "--threads", ctx.threads, "-q"]
        for kv in s["set"]:
            args += ["--set", kv]
        if s["pairs"]:
            args += ["--pairs", s["pairs"]]
        walls[scene] = run_cmd(args, ctx.log)
    (results / "runs.json").write_text(json.dumps({"scenes": s["scenes"], "wall_seconds": walls},
                                                  indent=1) + "\n")


def target_holds(data: dict) -> tuple[bool, list]:
    """(holds, [(lod, ratio)]) over the lods >= the target's minimum, from the summary."""
    min_lod = data["target"]["min_lod"]
    limit = data["target"]["btf_to_mipmap_at_most"]
    rows = [(s["lod"], s["btf_to_mipmap"]) for s in data["summary"] if s["lod"] >= min_lod]
    return bool(rows) and all(r <= limit for _, r in rows), rows


def section(ctx) -> str:
    results = ctx.section_results(NAME)
    runs = read_json(results / "runs.json")
    out = ["## Filtering correctness (thesis 5.1, figs. 5.1, 5.2)\n"]
    first = read_json(results / runs["scenes"][0] / "filtering.json")
    truth = first["settings"]["truth"]
    out.append(
        "Each surface rendered small in the synthesizer's rectified framing (thesis eq. 3.9), "
        "N = R / 2^lod pixels across, so that one pixel is one texel of pyramid level lod, by "
        "(a) Embree at " + str(truth["size"]) + " x " + str(truth["size"]) + " pixels (" +
        str(truth["size"] // first["package"]["resolution"]) + " R) with " + str(truth["spp"]) +
        " stratified samples each, box-filtered down to N by coverage (the pyramid's own filter, so (a) is what the BTF level would hold "
        "without compression, direction interpolation or sampling noise); (b) the BTF renderer "
        "at that lod (" + first["settings"]["btf_interpolation"] + " interpolation); (c) the "
        "relief renderer with trilinear mipmapped Ta/Td/Ts (footprint of the pixel on the "
        "plane through the ray's entry); (d) the relief renderer reading the finest texels. "
        "Error: RGB MSE of linear radiance over the pixels (a) covers completely (a method's "
        "empty pixel counts as 0), mean over the view/light pairs; the second figure in "
        "brackets includes the partly covered border pixels, radiance premultiplied by "
        "coverage. Where (b)'s error comes from: 'uncompressed' is the pyramid level itself "
        "(the synthesizer's own R-image of the exact pair, box-filtered: its sampling noise; "
        "mean over all pairs), 'package' the package's CPU reconstruction of levels lod..L-1 "
        "(sampling and PCA compression, no direction blend; mean over the pairs whose view "
        "and light are directions of the set), beside (b) over those same pairs. Per-pair "
        "figures are in filtering.json.\n")
    for scene in runs["scenes"]:
        data = read_json(results / scene / "filtering.json")
        pk = data["package"]
        out.append(f"### {scene}\n")
        out.append(
            f"R = {pk['resolution']}, {pk['spp']} spp, components "
            f"{'/'.join(str(c) for c in pk['components'])}, {len(data['pairs'])} pairs "
            f"(view / light theta,phi in degrees): " +
            ", ".join(f"{p['view']['theta']:g},{p['view']['phi']:g} / "
                      f"{p['light']['theta']:g},{p['light']['phi']:g}" for p in data["pairs"]) +
            f". Wall time {runs['wall_seconds'][scene]:.1f} s (synthesis included).\n")
        rows = []
        for s in data["summary"]:
            row = [s["lod"], s["size"]]
            for key, _ in METHODS:
                row.append(f"{s[key]['mean_mse']:.3e} ({s[key]['mean_mse_premultiplied']:.3e})")
            row.append(s["btf_to_mipmap"])
            row += [s["pyramid_mean_mse"]]
            if s["pairs_in_set"] > 0:
                row += [s["package_mean_mse_in_set"], s["btf_mean_mse_in_set"]]
            else:
                row += [None, None]
            rows.append(row)
        out.append(table(["lod", "N"] + [label for _, label in METHODS] +
                         ["(b) / (c)", "uncompressed", "package (set pairs)",
                          "(b) (set pairs)"], rows))
        series = []
        for key, label in METHODS:
            points = [(s["lod"], s[key]["mean_mse"]) for s in data["summary"]
                      if s[key]["mean_mse"] > 0]
            if points:
                series.append({"title": label, "points": points, "style": "linespoints"})
        png = ctx.img / f"filtering_{scene}.png"
        plot(png, series, "lod (N = R / 2^{lod})", "RGB MSE against (a)",
             f"{scene}: error against box-filtered Embree", logy=True)
        out.append(image(f"img/filtering_{scene}.png",
                         f"{scene}: mean RGB MSE over the pairs against the box-filtered "
                         f"Embree truth, by lod"))
        # Strips: up to three pairs per scene, the first ones (nadir, low light, off nadir).
        for p in data["pairs"][:3]:
            if not p["image"]:
                continue
            name = f"filtering_{scene}_{p['image']}"
            shutil.copyfile(results / scene / p["image"], ctx.img / name)
            lods = ", ".join(str(c["lod"]) for c in p["lods"])
            out.append(image(
                f"img/{name}",
                f"{scene}, view {p['view']['theta']:g},{p['view']['phi']:g}, light "
                f"{p['light']['theta']:g},{p['light']['phi']:g}: rows lod {lods}; columns "
                f"(a) Embree box-filtered | (b) BTF | (c) relief mipmapped | (d) relief "
                f"unfiltered (sRGB; dark magenta: empty)"))
        if scene == TARGET_SCENE:
            holds, ratios = target_holds(data)
            limit = data["target"]["btf_to_mipmap_at_most"]
            if not ratios:
                out.append(f"Target on {scene}: no lod >= {data['target']['min_lod']} was run.\n")
            else:
                worst_lod, worst = max(ratios, key=lambda r: r[1])
                out.append(
                    f"**Target on {scene}** ((b)'s error at most {limit:.3g} of (c)'s at every "
                    f"lod >= {data['target']['min_lod']}): **{'met' if holds else 'not met'}**; "
                    f"the largest ratio is {worst:.3g} at lod {worst_lod}.\n")
            if holds != data["target"]["met"]:
                raise ReportError("filtering: the report's target check disagrees with the "
                                  "bench's")
    return "\n".join(out)
