#!/usr/bin/python3
"""What each way of skipping work gains (issue 8), measured in one run on one dataset and view:

  * transfer-function culling: a map that is transparent below a threshold, with and without --no-culling;
  * early ray termination: a nearly opaque map, --termination 0 against the default 1e-5;
  * threads: --threads 1 against --threads 2 (wall time; CPU time summed over the threads).

Each pair's images are compared with `tetscan diff` (culling and threads must give the same bits). Prints JSON.

  tools/bench_skipping.py ../shared/data/bluntfin/bluntfin_tets.vtk --size 512x512 --frames 3 \
      --json out/bench-skipping.json
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

from bench_output import emit_json

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def transfer_function(lo, hi, opacity_points, unit):
    mid = 0.5 * (lo + hi)
    return {"RGBPoints": [lo, 0.23, 0.299, 0.754, mid, 0.865, 0.865, 0.865, hi, 0.706, 0.016, 0.150],
            "Points": [v for s, a in opacity_points for v in (s, a, 0.5, 0.0)], "unit_distance": unit}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mesh")
    ap.add_argument("--size", default="512x512")
    ap.add_argument("--frames", type=int, default=3)
    ap.add_argument("--view", default="30,20", help="azimuth,elevation")
    ap.add_argument("--binary", default=os.path.join(ROOT, "build", "src", "cli", "tetscan"))
    ap.add_argument("--json")
    args = ap.parse_args()
    az, el = args.view.split(",")
    with tempfile.TemporaryDirectory() as tmp:
        # The field's range and the default map's unit distance, from a tiny render's stats.
        stats = os.path.join(tmp, "probe.json")
        subprocess.run([args.binary, "render", args.mesh, "-o", os.path.join(tmp, "probe.exr"), "--size", "8x8",
                        "--quiet", "--stats", stats], check=True)
        tf0 = json.load(open(stats))["scene"]["transfer_function"]
        lo, hi, unit = tf0["Points"][0], tf0["Points"][-4], tf0["unit_distance"]
        maps = {
            "threshold": transfer_function(lo, hi, [(lo, 0), (lo + 0.2 * (hi - lo), 0), (lo + 0.45 * (hi - lo), 0.6),
                                                    (hi, 1)], unit),
            "opaque": transfer_function(lo, hi, [(lo, 0.5), (hi, 1)], unit / 4),
        }
        for name, tf in maps.items():
            json.dump(tf, open(os.path.join(tmp, name + ".json"), "w"))

        def render(tag, tf, extra):
            cpu, wall = [], []
            image = os.path.join(tmp, tag + ".exr")
            for _ in range(args.frames):
                s = os.path.join(tmp, tag + ".stats.json")
                subprocess.run([args.binary, "render", args.mesh, "-o", image, "--size", args.size, "--quiet",
                                "--azimuth", az, "--elevation", el, "--tf", os.path.join(tmp, tf + ".json"),
                                "--stats", s] + extra, check=True)
                d = json.load(open(s))
                rank = d["per_rank"][0]
                cpu.append(rank["render_cpu_s"])
                wall.append(rank["render_s"])
            return {"render_cpu_s": statistics.median(cpu), "render_wall_s": statistics.median(wall),
                    "fragments": rank["fragments"], "triangles": d["triangles"], "culled": d["culled"],
                    "terminated_pixels": rank["terminated_pixels"], "segments_skipped": rank["segments_skipped"],
                    "threads": rank["threads"], "image": image}

        def compare(a, b):
            out = subprocess.run([args.binary, "diff", a["image"], b["image"], "--json", "--fail", "0"],
                                 capture_output=True, text=True).stdout
            return json.loads(out)["max_error"]

        rows = {}
        off = render("culling-off", "threshold", ["--threads", "1", "--no-culling"])
        on = render("culling-on", "threshold", ["--threads", "1"])
        rows["tf_culling"] = {"off": off, "on": on, "cpu_speedup": off["render_cpu_s"] / on["render_cpu_s"],
                              "max_difference": compare(off, on)}
        full = render("termination-off", "opaque", ["--threads", "1", "--termination", "0"])
        early = render("termination-on", "opaque", ["--threads", "1"])
        rows["early_termination"] = {"off": full, "on": early,
                                     "cpu_speedup": full["render_cpu_s"] / early["render_cpu_s"],
                                     "max_difference": compare(full, early), "bound": 1e-5}
        one = render("threads-1", "threshold", ["--threads", "1", "--no-culling"])
        two = render("threads-2", "threshold", ["--threads", "2", "--no-culling"])
        rows["threads"] = {"one": one, "two": two, "wall_speedup": one["render_wall_s"] / two["render_wall_s"],
                           "cpu_ratio": two["render_cpu_s"] / one["render_cpu_s"], "max_difference": compare(one, two)}
        for r in rows.values():
            for v in r.values():
                if isinstance(v, dict):
                    v.pop("image", None)
    out = {"mesh": args.mesh, "size": args.size, "view": args.view, "frames": args.frames, "results": rows}
    emit_json(out, args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
