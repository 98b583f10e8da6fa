# SPDX-License-Identifier: GPL-3.0-or-later
"""The 1000-mission campaign's figures as Markdown (scripts/campaign-ship-tanks merge).

Usage: /usr/bin/python3 scripts/ship-tanks-table.py STORE OUT
Reads the merged campaigns OUT/{d0,d1} and their parts OUT/KIND-mended (seeds 1-160, the tanks the
mission was mended on) and OUT/KIND-new (seeds above 160, never looked at before), each written by
`manhole campaign merge` (its summary.json carries the Clopper-Pearson bounds), and the kept shards'
shard.txt in STORE. Prints the Markdown on stdout.
"""
import glob
import json
import os
import sys


def load(out, name):
    p = os.path.join(out, name, "summary.json")
    if not os.path.exists(p):
        return None
    s = json.load(open(p))
    runs = [json.load(open(f)) for f in sorted(glob.glob(os.path.join(out, name, "runs", "*.json")))]
    s["_not_all"] = sorted(r.get("seed", 0) for r in runs if r.get("all_reachable_visited") is False)
    return s


def seeds(xs, limit=60):
    xs = sorted(xs)
    t = ", ".join(str(x) for x in xs[:limit])
    return (t + (f", … ({len(xs)} in all)" if len(xs) > limit else "")) or "none"


ROWS = [
    ("runs", lambda s: str(s["runs"])),
    ("collisions (runs with one)", lambda s: f"**{s['collisions']}** ({s['runs_with_collision']})"),
    ("monitor violations (runs with one)",
     lambda s: f"**{s['safety']['invariant_violations']}** ({s['safety']['runs_with_violation']})"),
    ("true manholes called `false_manhole`", lambda s: f"**{s['safety']['true_manholes_called_false']}**"),
    ("worst clearance", lambda s: "-" if s["worst_clearance_m"] is None else f"{100 * s['worst_clearance_m']:.1f} cm"),
    ("every reachable compartment visited (95 % CP lower)",
     lambda s: f"{s['reachable']['runs_all_visited']} of {s['reachable']['runs']} "
               f"({s['reachable']['runs_all_visited_ci95_lower']:.3f})"),
    ("reachable compartments visited", lambda s: f"{s['reachable']['visited']} of {s['reachable']['compartments']}"),
    ("runs `failed`", lambda s: str(s["safety"]["runs_failed"])),
    ("home, of the runs not `failed` (95 % CP lower)",
     lambda s: f"{s['safety']['home_reached']} of {s['safety']['runs_not_failed']} "
               f"({s['safety']['home_reached_ci95_lower']:.3f})"),
    ("manholes traversed (from glimpses; of those without a truth)",
     lambda s: f"{s['traversed']['manholes']} ({s['traversed']['from_glimpse']}; "
               f"{s['traversed']['from_glimpse_without_truth']})"),
    ("worst manhole estimate of those traversed",
     lambda s: "-" if s["traversed"]["worst_error_cm"] is None else
     f"{s['traversed']['worst_error_cm']:.1f} cm (seed {s['traversed']['worst_error_at']['seed']} "
     f"{s['traversed']['worst_error_at']['truth']})"),
    ("simulated mission time p50 / p95 / max",
     lambda s: f"{s['mission_time_s']['p50']:.0f} / {s['mission_time_s']['p95']:.0f} / {s['mission_time_s']['max']:.0f} s"),
]


def main():
    store, out = sys.argv[1], sys.argv[2]
    commit = open(os.path.join(store, "COMMIT")).read().strip()
    lines = ["# The 1000 missions over generated ship tanks (issue 26)", "",
             f"At {commit}, written by `scripts/campaign-ship-tanks merge` from the shards kept here. "
             "Seeds 1-160 are the tanks the mission was mended on; the seeds above 160 were never looked at "
             "before this campaign.", ""]
    for kind, title in (("d0", "Without drift (seeds 1-800)"), ("d1", "With 1 % drift (seeds 1-200)")):
        parts = [(h, load(out, n)) for h, n in (("all", kind), ("seeds 1-160", kind + "-mended"),
                                                  ("seeds 161+", kind + "-new"))]
        parts = [(h, s) for h, s in parts if s is not None]
        if not parts:
            lines += [f"## {title}", "", "No shard kept yet.", ""]
            continue
        lines += [f"## {title}: {parts[0][1]['runs']} runs so far", "",
                  "| | " + " | ".join(h for h, _ in parts) + " |", "|---|" + "---|" * len(parts)]
        lines += [f"| {name} | " + " | ".join(fn(s) for _, s in parts) + " |" for name, fn in ROWS]
        s = parts[0][1]
        lines += ["",
                  f"- Not home: {seeds(r['seed'] for r in s['safety']['not_home_runs'])}.",
                  f"- Not every reachable compartment: {seeds(s['_not_all'])}.",
                  f"- True manholes called false: {seeds(str(r['seed']) + ' ' + r['truth'] for r in s['safety']['false_true_runs'])}.",
                  "- Not complete, by reason: see `failures` in the merged summary.json.", ""]
    lines += ["## Shards", "", "| shard | wall | started | on |", "|---|---|---|---|"]
    for d in sorted(glob.glob(os.path.join(store, "d*-s*"))):
        t = open(os.path.join(d, "shard.txt")).read().splitlines()
        w = t[1].split(", ") if len(t) > 1 else ["?"]
        lines.append(f"| {os.path.basename(d)} | {w[0].replace('wall ', '')} | "
                     f"{w[1].replace('started ', '') if len(w) > 1 else ''} | {', '.join(w[2:])} |")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
