"""What every report section shares: the run context, Markdown tables, gnuplot plots, image
strips and running the project's binaries.

Every number a section prints comes from a run it made (results under ctx.results) or from
the thesis's figures (ctx.thesis, bench/thesis-figures.json); nothing is typed in by hand.
Plots are drawn by gnuplot (pngcairo), image strips by oiiotool, both from Debian.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path


@dataclass
class Context:
    root: Path  # the repository
    bin: Path  # build/bin with the binaries
    results: Path  # scratch: raw results of the runs, one folder per section
    out: Path  # the report folder (index.md)
    img: Path  # out / "img": plots and pictures, referenced as "img/NAME.png"
    small: bool  # the quick mode the test suite runs
    threads: int
    thesis: dict = field(default_factory=dict)
    log: object = sys.stderr

    def section_results(self, name: str) -> Path:
        path = self.results / name
        path.mkdir(parents=True, exist_ok=True)
        return path


class ReportError(RuntimeError):
    """One line that names what went wrong (a failed command, a missing result)."""


def fmt(x) -> str:
    """Numbers as a reader wants them: ints plain, floats with 4 significant digits."""
    if x is None:
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return f"{x:,}" if abs(x) >= 10000 else str(x)
    if isinstance(x, float):
        if not math.isfinite(x):
            raise ReportError(f"non-finite value {x!r} in a report table")
        if x == 0.0:
            return "0"
        magnitude = abs(x)
        if 1e-3 <= magnitude < 1e5:
            digits = max(0, 3 - int(math.floor(math.log10(magnitude))))
            text = f"{x:.{digits}f}"
            # Trailing zeros say nothing here (4 significant digits at most): 0.5, 1.5, 8.
            return text.rstrip("0").rstrip(".") if "." in text else text
        return f"{x:.3e}"
    return str(x)


def table(columns: list[str], rows: list[list]) -> str:
    """A Markdown table; cells go through fmt()."""
    if not columns:
        raise ReportError("table without columns")
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for row in rows:
        if len(row) != len(columns):
            raise ReportError(f"table row has {len(row)} cells, expected {len(columns)}: {row}")
        lines.append("| " + " | ".join(fmt(c) for c in row) + " |")
    return "\n".join(lines) + "\n"


def _gnuplot_string(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def plot(png: Path, series: list[dict], xlabel: str, ylabel: str, title: str,
         logx: bool = False, logy: bool = False, size: tuple[int, int] = (800, 500)) -> None:
    """Draws `series` ([{"title", "points": [(x, y), ...], "style": "points" | "lines" |
    "linespoints"}]) into `png` with gnuplot. Points that cannot be drawn on a log axis
    (<= 0) or that are not finite are an error: they would silently vanish."""
    if shutil.which("gnuplot") is None:
        raise ReportError("gnuplot not found (scripts/setup.sh installs gnuplot-nox)")
    if not series:
        raise ReportError(f"plot {png.name}: no series")
    png.parent.mkdir(parents=True, exist_ok=True)
    script = [
        f"set terminal pngcairo size {size[0]},{size[1]} enhanced font 'DejaVu Sans,10'",
        f"set output {_gnuplot_string(str(png))}",
        f"set title {_gnuplot_string(title)}",
        f"set xlabel {_gnuplot_string(xlabel)}",
        f"set ylabel {_gnuplot_string(ylabel)}",
        "set grid",
        "set key outside right top",
    ]
    if logx:
        script.append("set logscale x")
    if logy:
        script.append("set logscale y")
        script.append("set format y '10^{%L}'")
    data_blocks, plot_terms = [], []
    for k, s in enumerate(series):
        points = list(s.get("points", []))
        if not points:
            raise ReportError(f"plot {png.name}: series '{s.get('title', k)}' has no points")
        lines = []
        for x, y in points:
            x, y = float(x), float(y)
            if not (math.isfinite(x) and math.isfinite(y)):
                raise ReportError(f"plot {png.name}: non-finite point ({x}, {y})")
            if (logx and x <= 0) or (logy and y <= 0):
                raise ReportError(f"plot {png.name}: point ({x}, {y}) on a log axis")
            lines.append(f"{x!r} {y!r}")
        data_blocks.append(f"$d{k} << EOD\n" + "\n".join(lines) + "\nEOD")
        style = s.get("style", "linespoints")
        extra = " pt 7 ps 1.2" if style in ("points", "linespoints") else ""
        extra += " lw 2" if style in ("lines", "linespoints") else ""
        plot_terms.append(f"$d{k} using 1:2 with {style}{extra} title {_gnuplot_string(s.get('title', ''))}")
    text = "\n".join(data_blocks + script) + "\nplot " + ", ".join(plot_terms) + "\n"
    done = subprocess.run(["gnuplot"], input=text, text=True, capture_output=True)
    if done.returncode != 0 or not png.exists():
        raise ReportError(f"gnuplot failed for {png.name}: {done.stderr.strip().splitlines()[-1:]}")


def montage(out_png: Path, images: list[Path], height: int = 160) -> None:
    """The images side by side in one PNG, each scaled (box filter, so small renders stay
    visibly pixelated) to `height` pixels; EXR inputs are linear radiance and are converted
    to sRGB, PNG inputs are taken as they are."""
    if not images:
        raise ReportError(f"montage {out_png.name}: no images")
    out_png.parent.mkdir(parents=True, exist_ok=True)
    args = ["oiiotool"]
    for image in images:
        image = Path(image)
        if not image.exists():
            raise ReportError(f"montage {out_png.name}: missing image {image}")
        args += ["-i", str(image), "--ch", "R,G,B"]
        if image.suffix.lower() == ".exr":
            args += ["--colorconvert", "linear", "sRGB"]
        args += ["--resize:filter=box", f"0x{height}"]
    args += ["--mosaic:pad=4", f"{len(images)}x1", "-d", "uint8", "-o", str(out_png)]
    run_cmd(args, None)


def run_cmd(args: list, log=None, cwd: Path | None = None, env: dict | None = None) -> float:
    """Runs a command, with `env` added to this process's environment; returns its wall time
    in seconds. Raises ReportError with the last line of its stderr when it fails."""
    args = [str(a) for a in args]
    if log is not None:
        print("report: " + " ".join(args), file=log, flush=True)
    full_env = None if env is None else {**os.environ, **{k: str(v) for k, v in env.items()}}
    start = time.perf_counter()
    done = subprocess.run(args, cwd=cwd, env=full_env, capture_output=True, text=True)
    seconds = time.perf_counter() - start
    if done.returncode != 0:
        tail = (done.stderr.strip() or done.stdout.strip()).splitlines()[-1:] or ["(no output)"]
        raise ReportError(f"{Path(args[0]).name} failed (exit {done.returncode}): {tail[0]}")
    return seconds


def read_json(path: Path) -> dict:
    try:
        with open(path) as f:
            return json.load(f)
    except FileNotFoundError:
        raise ReportError(f"missing result {path} (was the section run?)") from None
    except json.JSONDecodeError as e:
        raise ReportError(f"{path}: not valid JSON ({e})") from None


def add_to_json(path: Path, fields: dict) -> None:
    """Adds `fields` (e.g. the measured wall time of the run that wrote it) to a result file."""
    data = read_json(path)
    data.update(fields)
    path.write_text(json.dumps(data, indent=1) + "\n")


def preset_name(components) -> str:
    """Component counts Y/Cb/Cr as the thesis's tables write them: "8/2/2"."""
    return "/".join(str(c) for c in components)


def gl_env(ctx) -> dict:
    """llvmpipe rasterizes on the CPU with threads of its own: give it the report's budget."""
    return {"LP_NUM_THREADS": ctx.threads}


def image(path: str, caption: str) -> str:
    """Markdown for a picture with its caption below."""
    return f"![{caption}]({path})\n\n*{caption}*\n"
