#!/usr/bin/python3
"""Turns the rows of the numerical stress suite (tests/stress_*_test.cpp, issue 7) into the markdown table
of docs/stress.md.

The tests write one JSON object per case to DIR/<test>.<case>.json when TETSCAN_STRESS_REPORT=DIR is set.
Usage:
    tools/stress_table.py DIR                      # print the table
    tools/stress_table.py DIR --update docs/stress.md   # replace the table between the markers in that file
"""
import argparse
import glob
import json
import os
import sys

BEGIN = "<!-- stress-table:begin -->"
END = "<!-- stress-table:end -->"


def fmt(value):
    if isinstance(value, str):
        return value
    if value == 0:
        return "0"
    return "%.3g" % value


def table(rows):
    lines = ["| test | case | size | compared with | max error (pixel, channel) | tolerance | why that tolerance | "
             "lost/doubled | result |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        test = r["test"].split(".", 1)[-1]
        i, j, c = r.get("worst_pixel", [-1, -1, -1])
        worst = "%s (%d, %d, %s)" % (fmt(r["max_error"]), i, j, "RGBA"[c] if 0 <= c < 4 else "-")
        note = (" — " + r["note"]) if r.get("note") else ""
        lines.append("| %s | %s%s | %s | %s | %s | %s | %s | %d | %s |" % (
            test, r["case"], note, r["size"], r["compared_with"], worst, fmt(r["tolerance"]),
            r["tolerance_reason"], r["broken_chains"], "pass" if r["pass"] else "**FAIL**"))
    passed = sum(1 for r in rows if r["pass"])
    lines.append("")
    lines.append("%d cases, %d pass, %d fail." % (len(rows), passed, len(rows) - passed))
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dir", help="the TETSCAN_STRESS_REPORT directory")
    parser.add_argument("--update", metavar="MD", help="replace the table between the markers of this file")
    args = parser.parse_args()
    files = sorted(glob.glob(os.path.join(args.dir, "*.json")))
    if not files:
        sys.exit("stress_table.py: no rows (*.json) in %s; run the stress tests with TETSCAN_STRESS_REPORT=%s"
                 % (args.dir, args.dir))
    rows = []
    for f in files:
        try:
            with open(f) as fh:
                rows.append(json.load(fh))
        except (OSError, ValueError) as e:
            sys.exit("stress_table.py: %s: %s" % (f, e))
    order = ["StressLattice", "StressGeometry", "StressView"]
    rows.sort(key=lambda r: (order.index(r["test"].split(".")[0]) if r["test"].split(".")[0] in order else 99,
                             r["test"], r["case"]))
    text = table(rows)
    if not args.update:
        print(text)
        return
    with open(args.update) as fh:
        doc = fh.read()
    if BEGIN not in doc or END not in doc:
        sys.exit("stress_table.py: %s has no %s ... %s markers" % (args.update, BEGIN, END))
    head, rest = doc.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    with open(args.update, "w") as fh:
        fh.write(head + BEGIN + "\n" + text + "\n" + END + tail)


if __name__ == "__main__":
    main()
