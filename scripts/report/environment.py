"""Environment light: what the 81 light directions cost against the sky's sharpness.

The runtime lights the BTF (and the relief renderer, so that the two agree) with the sky
folded onto the set's 81 light directions (README, "Scenes": light.environment). btf-check
--environment measures, per view, (a) GL relief against Embree under that same
discretization and (b) Embree's discretized image against Embree's converged one
(environment + BRDF sampling by MIS): (b) is what the discretization costs. It is shown for
skies of growing sharpness: the Preetham sky from hazy to clear, and a bright disc ("sun")
of shrinking angular radius over a dim uniform sky, each written here as a Radiance .hdr
lat-long map. The converged image's own Monte Carlo noise (half the MSE between two seeds)
is printed beside it: below it, (b) says nothing. bench-gl_environment adds the run-time
side: frame times under the sky against the directional light, and the refold time.
"""

from __future__ import annotations

import math
import struct

from common import ReportError, fmt, gl_env, plot, read_json, run_cmd, table

NAME = "environment"


def settings(small: bool) -> dict:
    if small:
        return {"scenes": {"plane": []}, "size": 8, "samples": 16,
                "skies": [("sky", 3.0), ("disc", 20.0)],
                "pairs": "0,0:0,0;51,200:0,0", "bench": ["--size", "64x64", "--frames", "1",
                                                         "--rounds", "1", "--rotations", "2"]}
    return {"scenes": {"plane": [], "stones": ["height.size=128"]}, "size": 32, "samples": 512,
            "skies": [("sky", 10.0), ("sky", 6.0), ("sky", 3.0), ("sky", 2.0), ("disc", 40.0),
                      ("disc", 20.0), ("disc", 10.0), ("disc", 5.0)],
            "pairs": "0,0:0,0;17,120:0,0;34,30:0,0;51,200:0,0;68,120:0,0",
            "bench": ["--size", "256x256", "--frames", "5", "--rounds", "3", "--rotations", "10"]}


def rgbe(r: float, g: float, b: float) -> bytes:
    v = max(r, g, b)
    if v < 1e-32:
        return b"\0\0\0\0"
    m, e = math.frexp(v)
    scale = m * 256.0 / v
    return bytes([int(r * scale), int(g * scale), int(b * scale), e + 128])


def write_disc(path, radius_deg: float, width: int = 256) -> None:
    """A lat-long map: a disc of angular radius `radius_deg` around (theta 45, phi 200)
    carrying irradiance 1 at normal incidence, over a uniform sky of radiance 0.05."""
    height = width // 2
    c = (math.radians(45.0), math.radians(200.0))
    centre = (math.sin(c[0]) * math.cos(c[1]), math.sin(c[0]) * math.sin(c[1]), math.cos(c[0]))
    solid = 2.0 * math.pi * (1.0 - math.cos(math.radians(radius_deg)))
    disc = 1.0 / solid
    rows = []
    for j in range(height):
        theta = math.pi * (j + 0.5) / height
        row = bytearray()
        for i in range(width):
            phi = 2.0 * math.pi * (i + 0.5) / width
            w = (math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), math.cos(theta))
            inside = sum(a * b for a, b in zip(w, centre)) >= math.cos(math.radians(radius_deg))
            value = 0.05 + (disc if inside and theta < 0.5 * math.pi else 0.0)
            row += rgbe(value, value, value)
        rows.append(bytes(row))
    with open(path, "wb") as f:
        f.write(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n")
        f.write(f"-Y {height} +X {width}\n".encode())
        for row in rows:
            f.write(row)


def sky_name(kind: str, value: float) -> str:
    return f"sky T={fmt(value)}" if kind == "sky" else f"disc {fmt(value)} deg"


def sky_sets(ctx, kind: str, value: float) -> list[str]:
    if kind == "sky":
        return ["light.environment.generator=sky", f"light.environment.turbidity={value}",
                "light.environment.sun=[45,200]"]
    path = ctx.section_results(NAME) / f"disc_{value:g}.hdr"
    if not path.exists():
        write_disc(path, value)
    return [f"light.environment.file={path}"]


def run(ctx) -> None:
    s = settings(ctx.small)
    results = ctx.section_results(NAME)
    runs = []
    for scene, overrides in s["scenes"].items():
        for kind, value in s["skies"]:
            out = results / f"{scene}_{kind}_{value:g}"
            sets = overrides + sky_sets(ctx, kind, value) + [f"light.samples={s['samples']}"]
            seconds = run_cmd([ctx.bin / "btf-check", ctx.root / "scenes" / f"{scene}.json",
                               "-o", out, "-q", "--environment", "--size", s["size"],
                               "--pairs", s["pairs"]] + [a for o in sets for a in ("--set", o)],
                              ctx.log, env=gl_env(ctx))
            runs.append({"scene": scene, "kind": kind, "value": value, "dir": str(out),
                         "seconds": seconds, "sets": sets})
    # the run-time side on a small stones package (the plane's in small mode)
    scene = "plane" if ctx.small else "stones"
    package = results / f"{scene}.btf.exr"
    extra = [] if ctx.small else ["--set", "height.size=128", "--set", "btf.spp=1"]
    run_cmd([ctx.bin / "btf-synth", ctx.root / "scenes" / f"{scene}.json", "-q", "-o", package,
             "--threads", ctx.threads] + extra, ctx.log)
    run_cmd([ctx.bin / "bench-gl_environment", package, "-o", results / "frames.json"] + s["bench"],
            ctx.log, env=gl_env(ctx))
    (results / "runs.json").write_text(__import__("json").dumps(
        {"runs": runs, "bench_scene": scene, "bench": s["bench"], "size": s["size"],
         "samples": s["samples"], "pairs": s["pairs"]}))


def psnr(mse: float) -> float:
    return 200.0 if mse <= 1e-20 else min(200.0, 10.0 * math.log10(1.0 / mse))


def section(ctx) -> str:
    results = ctx.section_results(NAME)
    meta = read_json(results / "runs.json")
    out = ["## Environment light: the 81 directions against the sky's sharpness\n"]
    out.append(
        "The runtime lights the BTF with the sky folded onto the 81 light directions (each "
        "direction takes the sky's radiance integrated against its hat function, the weights "
        "the direction interpolation uses), and the relief renderer sums the same 81 "
        "directions with a shadow ray each. Per view, `btf-check --environment` compares GL "
        "relief with Embree under that discretization, and Embree's discretized image with "
        "its converged one (environment and BRDF sampling combined by MIS, "
        f"{meta['samples']} pairs per pixel). Images {meta['size']} x {meta['size']}, views "
        f"`{meta['pairs']}` (the lights there are ignored). Skies: the Preetham sky (sun at "
        "theta 45, phi 200 degrees) from hazy (T = 10) to clear (T = 2), and a disc of "
        "irradiance 1 over a uniform sky of radiance 0.05, shrinking. \"Noise\" is the PSNR "
        "of the converged image's own Monte Carlo noise: a discretization PSNR near it is "
        "noise-limited. Reproduce: `scripts/report.sh --sections environment`.\n")
    rows, series = [], {}
    for r in meta["runs"]:
        j = read_json(f"{r['dir']}/check.json")
        env = j["environment"]["discretization"]
        pairs = j["pairs"]
        gl = j["overall"]["away_from_grazing"]["median_psnr_db"]
        noise = psnr(env["median_converged_noise_mse"])
        rows.append([r["scene"], sky_name(r["kind"], r["value"]), gl, env["median_psnr_db"],
                     env["min_psnr_db"], noise, len(pairs), r["seconds"]])
        if r["kind"] == "disc":
            series.setdefault(r["scene"], []).append((r["value"], env["median_psnr_db"]))
    out.append(table(["scene", "sky", "GL relief vs Embree, same discretization: median PSNR [dB]",
                      "81 directions vs converged: median PSNR [dB]", "min [dB]",
                      "converged noise [dB]", "views", "check time [s]"], rows))
    if series and all(len(p) >= 2 for p in series.values()):
        png = ctx.img / "environment_discretization.png"
        plot(png, [{"title": k, "points": sorted(v)} for k, v in series.items()],
             "disc radius [degrees]", "PSNR, 81 directions vs converged [dB]",
             "What the 81 light directions cost as the sun shrinks", logx=True)
        out.append("\n![discretization error against the disc's radius]"
                   "(img/environment_discretization.png)\n")
    f = read_json(results / "frames.json")
    out.append(f"\n### Frame time under the sky ({meta['bench_scene']}, "
               f"{f['size'][0]}x{f['size'][1]}, lod {fmt(float(f['lod']))}, {f['renderer']})\n")
    out.append(table(["case", "median frame time [ms]"],
                     [[c["name"], c["median_ms"]] for c in f["cases"]]))
    out.append(f"\nRefolding when the sky turns (E_i on the CPU and the PCA fold on the GPU, "
               f"to glFinish): median {fmt(f['refold']['median_ms'])} ms; the folded maps take "
               f"{f['refold']['folded_bytes']} bytes. Command: `bench-gl_environment PACKAGE "
               f"{' '.join(meta['bench'])}`.\n")
    return "\n".join(out)
