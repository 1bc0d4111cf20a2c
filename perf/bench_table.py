#!/usr/bin/python3
"""Markdown table of coagflow_bench JSON results (--benchmark_out=F.json):
one row per kernel, one column per N, CPU time per particle (ns) [and the
main counter]. With 1 OpenMP thread the CPU time is the work itself, nearly
independent of the load of a shared machine.   bench_table.py F.json [F2.json ...]"""
import json
import sys
from collections import OrderedDict

UNIT = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def load(path):
    # A run that was stopped leaves the JSON without its closing brackets.
    text = open(path).read()
    for tail in ("", "]}", "\n]}"):
        try:
            return json.loads(text.rstrip().rstrip(",") + tail)
        except ValueError:
            continue
    return {"benchmarks": []}


def main():
    rows = OrderedDict()
    sizes = set()
    for path in sys.argv[1:]:
        for b in load(path).get("benchmarks", []):
            if "error_message" in b or b.get("run_type") == "aggregate":
                continue
            parts = b["name"].split("/")
            name, n = "/".join(parts[:-2]) if parts[-1] == "real_time" else "/".join(parts[:-1]), int(b["N"])
            cpu_ns = b["cpu_time"] * UNIT[b.get("time_unit", "ns")] * 1e9 / n
            extra = ""
            for key in ("pairs_per_particle", "contacts_per_particle", "cg_iterations", "cells", "rebuilds_per_step"):
                if key in b:
                    extra = "%s=%.3g" % (key, b[key])
                    break
            rows.setdefault(name.replace("BM_", ""), {})[n] = (cpu_ns, extra)
            sizes.add(n)
    sizes = sorted(sizes)
    print("| kernel | " + " | ".join("N=%.0e" % n for n in sizes) + " | note (largest N) |")
    print("|---|" + "---:|" * len(sizes) + "---|")
    for name, by_n in rows.items():
        cells = ["%.0f" % by_n[n][0] if n in by_n else "" for n in sizes]
        note = by_n[max(by_n)][1]
        print("| %s | %s | %s |" % (name, " | ".join(cells), note))


if __name__ == "__main__":
    main()
