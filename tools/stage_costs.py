#!/usr/bin/python3
"""What each stage of the row loop costs, from builds that run that stage twice; prints JSON, draws a bar plot.

perf's shares of a frame are skewed by where a stalled instruction's samples land (the sample after a slow load
is charged to the next instruction). This measures instead: a build of bench_frame in which one stage runs a second
time on the same inputs (its result discarded behind an empty asm, so the compiler keeps it) takes longer than the
unchanged build by about what the stage costs. The second run finds its data in cache and can overlap with the
first, so each figure is a lower bound of that stage's own time. Such builds are made by hand, one patch each
(docs/performance.md, "Where the time goes" lists the stages and how each was doubled); this tool alternates them
with the base build as tools/bench_ab.py does (each build's best row loop over ROUNDS processes) on each view, and
reports, per stage and view, the difference in milliseconds.

    tools/stage_costs.py BASE/tools/bench_frame ../shared/data/bluntfin/bluntfin_tets.vtk \\
        --stage kernel=/tmp/kernel/bench_frame --stage walk=/tmp/walk/bench_frame --rounds 3 \\
        --views front,oblique,side --json out/stage-costs.json --plot docs/images/stage-costs.png

The images of the doubled builds are the base build's (a doubled stage changes no pixel); the tool checks it.
"""
import argparse
import sys

# tools/ is the script's folder, so it is on the import path.
from bench_ab import run
from bench_output import emit_json, pyplot
from bench_render import VIEWS  # the named views: (azimuth, elevation, zoom)


def view_options(name):
    azimuth, elevation, zoom = VIEWS[name]
    return ["--azimuth", str(azimuth), "--elevation", str(elevation), "--zoom", str(zoom)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("base", help="bench_frame of the unchanged build")
    ap.add_argument("mesh")
    ap.add_argument("--stage", action="append", default=[], metavar="NAME=BINARY",
                    help="bench_frame of a build that runs stage NAME twice (repeatable)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--frames", type=int, default=3)
    ap.add_argument("--views", default="front,oblique,side")
    ap.add_argument("--json", help="also write the JSON here")
    ap.add_argument("--plot", help="PNG: milliseconds per stage and view")
    args = ap.parse_args()
    stages = []
    for item in args.stage:
        name, sep, binary = item.partition("=")
        if not sep or not name or not binary:
            ap.error("--stage takes NAME=BINARY, not %r" % item)
        stages.append((name, binary))
    if not stages:
        ap.error("at least one --stage is needed")
    views = args.views.split(",")
    for v in views:
        if v not in VIEWS:
            ap.error("unknown view %r (known: %s)" % (v, ", ".join(VIEWS)))

    metric = "row_loop_cpu_s"
    result = {"mesh": args.mesh, "base": args.base, "rounds": args.rounds, "frames": args.frames, "views": {}}
    same = True
    for v in views:
        extra = view_options(v)
        base_runs, base_fnv = [], set()
        per_stage = {name: {"binary": binary, "runs": [], "fnv": set()} for name, binary in stages}
        for _ in range(args.rounds):  # base, then each stage, alternated round by round
            value, _, fnv = run(args.base, args.mesh, args.frames, extra, metric)
            base_runs.append(value)
            base_fnv.add(fnv)
            for name, binary in stages:
                value, _, fnv = run(binary, args.mesh, args.frames, extra, metric)
                per_stage[name]["runs"].append(value)
                per_stage[name]["fnv"].add(fnv)
        base_min = min(base_runs)
        out = {"base_row_loop_s_min": base_min, "base_runs": base_runs, "image_fnv1a": sorted(base_fnv), "stages": {}}
        for name, s in per_stage.items():
            same = same and s["fnv"] == base_fnv and len(base_fnv) == 1
            doubled = min(s["runs"])
            out["stages"][name] = {"binary": s["binary"], "row_loop_s_min": doubled, "runs": s["runs"],
                                   "cost_ms": 1000 * (doubled - base_min),
                                   "share_of_base": (doubled - base_min) / base_min}
        result["views"][v] = out
    result["same_image"] = same
    emit_json(result, args.json)
    if args.plot:
        plt = pyplot()
        fig, ax = plt.subplots(figsize=(8, 3.8))
        width = 0.8 / len(views)
        for k, v in enumerate(views):
            costs = [result["views"][v]["stages"][name]["cost_ms"] for name, _ in stages]
            ax.bar([i + k * width for i in range(len(stages))], costs, width,
                   label="%s (row loop %.0f ms)" % (v, 1000 * result["views"][v]["base_row_loop_s_min"]))
        ax.set_xticks([i + width * (len(views) - 1) / 2 for i in range(len(stages))])
        ax.set_xticklabels([name for name, _ in stages], rotation=20, fontsize=8)
        ax.set_ylabel("ms added by running the stage twice")
        ax.set_title("Row loop cost by stage (%s)" % args.mesh.split("/")[-1], fontsize=9)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
    if not same:
        print("stage_costs: a doubled build renders another image than the base", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
