#!/usr/bin/python3
"""Instructions per fragment of each stage of the row loop, counted by callgrind; prints JSON, draws a bar plot.

Timings on a shared VM move by 2-3% between runs of one build (docs/performance.md), so a change of a few percent
cannot be resolved by time. Instruction counts can: callgrind counts every instruction bench_frame executes, the
same number on every run of the same build and input. This runs one frame of each named view under
`valgrind --tool=callgrind`, reads each stage's inclusive count (the out-of-line functions below, with everything
they call) and divides by the frame's fragments; "other row loop" is the rest of `renderStrip` (activation, the
x-buckets, the kept-crossing pass and the sort of new crossings, inlined there). Valgrind's CPU has no AVX-512, so
the AVX2 instances of the block kernel and of the span crossings run: the counts are those of an AVX2 machine.
Valgrind 3.19 does not decode every AVX encoding GCC emits; a build with one on its path stops with a message
naming the instruction and the function. Fewer instructions is not always less time (a cache miss costs more than a hundred), so read them next to
tools/bench_ab.py's times; on this machine the row loop runs at about three instructions per cycle.

    tools/instruction_counts.py build/tools/bench_frame ../shared/data/bluntfin/bluntfin_tets.vtk \\
        --views front,oblique,side --json out/instruction-counts.json --plot docs/images/instruction-counts.png
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

# tools/ is the script's folder, so it is on the import path.
from bench_output import emit_json, pyplot
from bench_render import VIEWS  # the named views: (azimuth, elevation, zoom)

# Stage name -> the function whose inclusive count it is (a regular expression on callgrind's function names).
STAGES = [
    ("block kernel (addSegments)", r"tetscan::AccurateIntegrator::addSegments\("),
    ("span crossings (SpanCrossingRow::add)", r"tetscan::SpanCrossingRow::add\("),
    ("ray walk (walkRay)", r"walkRay\("),
    ("row spans (rowSpan)", r"tetscan::ScreenTriangle::rowSpan\("),
    ("activation (completeSetup)", r"tetscan::TriangleSetup::completeSetup\("),
]
ROW_LOOP = r"tetscan::ScanlineRenderer::renderStrip\("


def inclusive_counts(profile):
    """Function name -> the largest inclusive instruction count callgrind_annotate lists for it (a function whose
    code comes from several files has one row per file; the row of its own file holds everything it runs)."""
    out = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", profile], check=True,
                         capture_output=True, text=True).stdout
    counts = {}
    for line in out.splitlines():
        m = re.match(r"^\s*([0-9,]+)\s+(?:\([^)]*\)\s+)?\S+?:(.*?)(?: \[[^]]*\])?$", line)
        if m:
            name, n = m.group(2), int(m.group(1).replace(",", ""))
            counts[name] = max(n, counts.get(name, 0))
    return counts


def count_of(counts, pattern):
    matches = [n for name, n in counts.items() if re.search(pattern, name)]
    return max(matches) if matches else 0


def profile_view(binary, mesh, view, size, tmp):
    azimuth, elevation, zoom = VIEWS[view]
    profile = os.path.join(tmp, f"callgrind-{view}.out")
    cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={profile}", binary, mesh, "--size", size,
           "--azimuth", str(azimuth), "--elevation", str(elevation), "--zoom", str(zoom), "--frames", "1"]
    run = subprocess.run(cmd, capture_output=True, text=True)
    if run.returncode != 0:
        if "unhandled instruction bytes" in run.stderr:
            # Valgrind 3.19 (Debian 12) does not decode every AVX encoding GCC emits, e.g. vmovq xmm, xmm in its
            # 0xD6 form; such code cannot be counted until it is compiled otherwise.
            line = next(l for l in run.stderr.splitlines() if "unhandled instruction bytes" in l)
            where = [l for l in run.stderr.splitlines() if " at 0x" in l][:1]
            sys.exit(f"instruction_counts.py: valgrind cannot decode an instruction of {binary} ({line.strip()}; "
                     f"{where[0].strip() if where else 'address unknown'})")
        sys.exit(f"instruction_counts.py: valgrind {binary} failed ({run.returncode}):\n{run.stderr[-2000:]}")
    frame = json.loads(run.stdout)
    counts = inclusive_counts(profile)
    fragments = frame["fragments"]
    row_loop = count_of(counts, ROW_LOOP)
    stages = {name: count_of(counts, pattern) for name, pattern in STAGES}
    stages["other row loop"] = row_loop - sum(stages.values())
    return {"view": view, "fragments": fragments, "spans": frame["spans"], "image_fnv1a": frame["image_fnv1a"],
            "row_loop_instructions": row_loop, "row_loop_per_fragment": round(row_loop / fragments, 1),
            "per_fragment": {name: round(n / fragments, 1) for name, n in stages.items()},
            "instructions": stages}


def plot(result, path):
    plt = pyplot()
    views = [v["view"] for v in result["views"]]
    names = list(result["views"][0]["per_fragment"])
    fig, ax = plt.subplots(figsize=(8, 4.5))
    bottom = [0.0] * len(views)
    for name in names:
        values = [v["per_fragment"][name] for v in result["views"]]
        ax.bar(views, values, bottom=bottom, label=name)
        bottom = [b + x for b, x in zip(bottom, values)]
    for k, total in enumerate(bottom):
        ax.text(k, total, f"{total:.0f}", ha="center", va="bottom")
    ax.set_ylabel("instructions per fragment (callgrind, AVX2 kernels)")
    ax.set_title(f"Row loop by stage: {os.path.basename(result['mesh'])} {result['size']}")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1, 1))
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("bench_frame", help="tools/bench_frame of the build to count")
    ap.add_argument("mesh")
    ap.add_argument("--views", default="front,oblique,side")
    ap.add_argument("--size", default="512x512")
    ap.add_argument("--json")
    ap.add_argument("--plot")
    args = ap.parse_args()
    for view in args.views.split(","):
        if view not in VIEWS:
            sys.exit(f"instruction_counts.py: unknown view {view} (known: {', '.join(VIEWS)})")
    for tool in ("valgrind", "callgrind_annotate"):
        if not shutil.which(tool):
            sys.exit(f"instruction_counts.py: {tool} not found (tools/setup installs valgrind)")
    with tempfile.TemporaryDirectory() as tmp:
        result = {"tool": "callgrind", "bench_frame": args.bench_frame, "mesh": args.mesh, "size": args.size,
                  "views": [profile_view(args.bench_frame, args.mesh, v, args.size, tmp)
                            for v in args.views.split(",")]}
    emit_json(result, args.json)
    if args.plot:
        plot(result, args.plot)


if __name__ == "__main__":
    main()
