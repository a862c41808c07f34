#!/usr/bin/env python3
"""Turns `camproj bench --json` output (one JSON object per line) into the Markdown tables
of docs/benchmarks.md: one table per case, each implementation's median and throughput,
and its throughput relative to the case's OpenCV reference (the first cv:: line).

    camproj bench --json > results.jsonl
    python3 tools/scripts/bench-tables.py results.jsonl
"""
import json
import sys


def main(path):
    cases = {}
    order = []
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line:
                continue
            r = json.loads(line)
            if r["case"] not in cases:
                cases[r["case"]] = []
                order.append(r["case"])
            cases[r["case"]].append(r)
    for case in order:
        rows = cases[case]
        ref = next((r for r in rows if r["implementation"].startswith("cv::")), None)
        print(f"**{case}** ({rows[0]['threads']} threads)\n")
        print("| implementation | median | throughput | vs OpenCV |")
        print("|---|---|---|---|")
        for r in rows:
            ratio = ""
            if ref is not None and r is not ref and ref["throughput"] > 0:
                ratio = f"{r['throughput'] / ref['throughput']:.2f}x"
            print(f"| {r['implementation']} | {r['median_ms']:.2f} ms | "
                  f"{r['throughput']:.1f} {r['unit']} | {ratio} |")
        print()


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: bench-tables.py RESULTS.jsonl")
    main(sys.argv[1])
