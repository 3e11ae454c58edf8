#!/usr/bin/env python3
"""Summarises bench/peers/hard.sh: per family and overall, on the solvable
worlds the first run's reach, collisions and path length / lower bound, the
same for the second (learned) run and how often it did worse; on the
enclosed (unreachable) worlds how many runs ended with status no-path.

    hard_report.py --worlds DIR/worlds --runs DIR/runs [--command CMD] [--json OUT]

Python 3 standard library only. Prints Markdown.
"""
import argparse
import json
import math
import os
import sys
from collections import Counter


def percentile(values, q):
    """Linear interpolation between closest ranks (numpy's default)."""
    if not values:
        return None
    v = sorted(values)
    pos = (len(v) - 1) * q
    lo, hi = math.floor(pos), math.ceil(pos)
    return v[lo] + (v[hi] - v[lo]) * (pos - lo)


def fmt(x, digits=2):
    if x is None:
        return "–"
    if isinstance(x, float):
        return f"{x:.{digits}f}"
    return str(x)


def pct(n, d):
    return f"{n}/{d} ({100.0 * n / d:.0f} %)" if d else "–"


def load(worlds_dir, runs_dir):
    manifest = json.load(open(os.path.join(worlds_dir, "manifest.json")))
    rows = []
    for w in manifest["worlds"]:
        name = w["name"]
        row = dict(w)
        row["runs"] = None
        row["exit"] = None
        row["wall_s"] = None
        rc_path = os.path.join(runs_dir, name + ".rc")
        if os.path.exists(rc_path):
            parts = open(rc_path).read().split()
            row["exit"] = int(parts[0]) if parts else None
            row["wall_s"] = float(parts[1]) if len(parts) > 1 else None
        js = os.path.join(runs_dir, name + ".json")
        if os.path.exists(js):
            try:
                row["runs"] = json.load(open(js)).get("runs")
            except (ValueError, OSError):
                row["runs"] = None
        rows.append(row)
    return manifest, rows


def run_status(row, k):
    """Status of run k, or why there is none."""
    if row["exit"] is None:
        return "not-run"
    if row["runs"] is None or len(row["runs"]) <= k:
        return "timeout" if row["exit"] == 124 else f"error-{row['exit']}"
    return row["runs"][k].get("status", "?")


def summarise(rows):
    sol = [r for r in rows if r["solvable"] and not r["enclosed"]]
    enc = [r for r in rows if r["enclosed"]]
    s = {"solvable": len(sol), "enclosed": len(enc)}
    s["ran"] = sum(1 for r in rows if r["exit"] is not None)
    reached1 = [r for r in sol if r["runs"] and r["runs"][0].get("reached")]
    reached2 = [r for r in sol if r["runs"] and len(r["runs"]) > 1 and r["runs"][1].get("reached")]
    s["reached_first"] = len(reached1)
    s["reached_learned"] = len(reached2)
    s["first_status"] = dict(Counter(run_status(r, 0) for r in sol))
    all_runs = [x for r in rows if r["runs"] for x in r["runs"]]
    s["collisions"] = sum(int(x.get("collisions", 0) or 0) for x in all_runs)
    for k in (0, 1):
        s[f"collisions_run{k + 1}"] = sum(int(r["runs"][k].get("collisions", 0) or 0)
                                          for r in rows if r["runs"] and len(r["runs"]) > k)
    s["collisions_first_solvable"] = sum(int(r["runs"][0].get("collisions", 0) or 0)
                                         for r in sol if r["runs"])
    s["worlds_with_collisions"] = sum(1 for r in rows if r["runs"] and
                                      any((x.get("collisions") or 0) > 0 for x in r["runs"]))
    if any("unsafe_disks" in x for x in all_runs):
        s["unsafe_disks"] = sum(int(x.get("unsafe_disks", 0) or 0) for x in all_runs)
    if any("max_intrusion" in x for x in all_runs):
        s["max_intrusion"] = max(float(x.get("max_intrusion", 0) or 0) for x in all_runs)

    def ratios(k, group):
        out = []
        for r in group:
            lb = r.get("lower_bound")
            x = r["runs"][k]
            if lb and lb > 0 and x.get("reached"):
                out.append(float(x["path_length"]) / lb)
        return out

    for key, k, group in (("first", 0, reached1), ("learned", 1, reached2)):
        v = ratios(k, group)
        s[key + "_ratio"] = {"n": len(v), "median": percentile(v, 0.5),
                             "p90": percentile(v, 0.9), "max": max(v) if v else None}
    both = [r for r in sol if r["runs"] and len(r["runs"]) > 1 and r["runs"][0].get("reached")
            and r["runs"][1].get("reached")]
    s["both_reached"] = len(both)
    s["learned_worse"] = sum(1 for r in both
                             if float(r["runs"][1]["performance"]) > float(r["runs"][0]["performance"]) + 1e-9)
    s["learned_worse_any"] = sum(1 for r in sol if r["runs"] and len(r["runs"]) > 1
                                 and float(r["runs"][1].get("performance", 0)) >
                                 float(r["runs"][0].get("performance", 0)) + 1e-9)
    s["enclosed_no_path_first"] = sum(1 for r in enc if run_status(r, 0) == "no-path")
    s["enclosed_no_path_both"] = sum(1 for r in enc if run_status(r, 0) == "no-path"
                                     and run_status(r, 1) == "no-path")
    s["enclosed_status"] = dict(Counter(run_status(r, 0) for r in enc))
    s["enclosed_reached"] = sum(1 for r in enc if r["runs"] and any(x.get("reached") for x in r["runs"]))
    # The planner's own time per partial plan (planner_ms: the run's wall time
    # less the simulated robot driving and its sensors), over the solvable
    # worlds that run reached.
    for key, k, group in (("first", 0, reached1), ("learned", 1, reached2)):
        v = [float(r["runs"][k]["planner_ms"]) / max(1, int(r["runs"][k]["partial_plans"]))
             for r in group if "planner_ms" in r["runs"][k]]
        s[key + "_decision_ms"] = {"n": len(v), "median": percentile(v, 0.5), "p90": percentile(v, 0.9)}
    walls = [r["wall_s"] for r in rows if r["wall_s"] is not None]
    s["wall_s_median"] = percentile(walls, 0.5)
    s["timeouts"] = sum(1 for r in rows if r["exit"] == 124)
    return s


def table(summaries, order):
    cols = [
        ("family", lambda s: s["_name"]),
        ("solvable", lambda s: s["solvable"]),
        ("reached, run 1", lambda s: pct(s["reached_first"], s["solvable"])),
        ("reached, run 2", lambda s: pct(s["reached_learned"], s["solvable"])),
        ("collisions run 1 / run 2 (worlds)", lambda s: f"{s['collisions_run1']} / {s['collisions_run2']}"
                                                      f" ({s['worlds_with_collisions']})"),
        ("run 1 ratio median / p90 / max", lambda s: " / ".join(
            fmt(s["first_ratio"][k]) for k in ("median", "p90", "max"))),
        ("run 2 ratio median / p90 / max", lambda s: " / ".join(
            fmt(s["learned_ratio"][k]) for k in ("median", "p90", "max"))),
        ("run 2 Π > run 1 Π (both reached)", lambda s: f"{s['learned_worse']}/{s['both_reached']}"),
        ("enclosed: no-path run 1 (both runs)",
         lambda s: f"{s['enclosed_no_path_first']}/{s['enclosed']} ({s['enclosed_no_path_both']})"),
        ("timeouts", lambda s: s["timeouts"]),
    ]
    if any(s.get("first_decision_ms", {}).get("n") for s in summaries.values()):
        cols.append(("planner ms per partial plan, run 1 / run 2: median (p90)", lambda s: " / ".join(
            f"{fmt(s[k]['median'], 2)} ({fmt(s[k]['p90'], 2)})" for k in ("first_decision_ms", "learned_decision_ms"))))
    if any("unsafe_disks" in s for s in summaries.values()):
        cols.append(("unsafe disks", lambda s: s.get("unsafe_disks", "–")))
    if any("max_intrusion" in s for s in summaries.values()):
        cols.append(("max intrusion", lambda s: fmt(s.get("max_intrusion"), 4)))
    lines = ["| " + " | ".join(c[0] for c in cols) + " |",
             "|" + "|".join("---" for _ in cols) + "|"]
    for name in order:
        s = summaries[name]
        s["_name"] = name if name != "all" else "**all**"
        lines.append("| " + " | ".join(str(c[1](s)) for c in cols) + " |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worlds", required=True, help="directory with manifest.json")
    ap.add_argument("--runs", required=True, help="directory with <name>.json / .rc")
    ap.add_argument("--command", default="", help="command line to quote")
    ap.add_argument("--json", default="", help="also write the figures as JSON here")
    a = ap.parse_args()
    manifest, rows = load(a.worlds, a.runs)
    not_run = [r for r in rows if r["exit"] is None]
    if len(not_run) < len(rows):  # summarise what ran (hard.sh --only runs a subset)
        rows = [r for r in rows if r["exit"] is not None]
    families = []
    for r in rows:
        if r["family"] not in families:
            families.append(r["family"])
    summaries = {f: summarise([r for r in rows if r["family"] == f]) for f in families}
    summaries["all"] = summarise(rows)
    order = families + ["all"]
    out = []
    if a.command:
        out.append(f"Command: `{a.command}`\n")
    total = summaries["all"]
    out.append(f"{len(rows)} worlds ({total['solvable']} solvable, {total['enclosed']} enclosed) run, "
               f"{len(manifest['worlds']) - len(rows)} of the manifest's not run; "
               f"median wall time per case {fmt(total['wall_s_median'], 0)} s.\n")
    out.append(table(summaries, order))
    out.append("")
    out.append("Ratio = path_length / lower bound over the solvable worlds that run reached "
               "(the bound: shortest path in F' ⊇ F, bench/peers/lower_bound.h). "
               "Π = performance (T + λ|π|, lower is better). Collisions: summed over all worlds, solvable and enclosed; (worlds): how many had any. Unsafe disks / max intrusion, when mdle reports them: free disks used that hold an obstacle point (sum over all runs) and the largest radius - true clearance (m).\n")
    out.append("First-run status on the solvable worlds:\n")
    for name in order:
        st = summaries[name]["first_status"]
        out.append(f"- {name}: " + ", ".join(f"{k} {v}" for k, v in sorted(st.items())))
    out.append("")
    out.append("First-run status on the enclosed worlds:\n")
    for name in order:
        st = summaries[name]["enclosed_status"]
        out.append(f"- {name}: " + (", ".join(f"{k} {v}" for k, v in sorted(st.items())) or "none"))
    out.append("")
    failed = [r for r in rows if r["solvable"] and not r["enclosed"]
              and not (r["runs"] and r["runs"][0].get("reached"))]
    out.append(f"Solvable worlds not reached in run 1 ({len(failed)}): name, status run 1 / run 2, "
               "lower bound, bottleneck clearance (the narrowest gap is about twice it):\n")
    for r in failed:
        out.append(f"- {r['name']}: {run_status(r, 0)} / {run_status(r, 1)}, bound "
                   f"{fmt(r.get('lower_bound'))} m, bottleneck {fmt(r.get('bottleneck_clearance'), 3)} m")
    print("\n".join(out))
    if a.json:
        for s in summaries.values():
            s.pop("_name", None)
        json.dump(summaries, open(a.json, "w"), indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
