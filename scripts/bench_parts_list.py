#!/usr/bin/env python3
"""Parts-list timing of issue 25: 10 models against the case-1 scan in one run (method
ours_parts) against the carton alone (ours), both on the same machine in the same invocation,
medians over --runs; plus the 10 models one at a time (ours, one run), with the false instances
each way. Writes DIR/parts_list.json and DIR/parts_list.md.

Usage: scripts/bench_parts_list.py [--build build] [--out bench/results/parts_list]
                                   [--runs 3] [--threads 2] [--resolution 1.0]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

# The carton (case 1's four targets) and nine objects of the generalization pool the scene does
# not hold.
ABSENT = ["jig", "force_feedback_device", "bunny", "fandisk", "pinion", "spool", "armadillo",
          "gearwheel", "couplingdown"]


def run_task(bench, task):
    """The task's final JSON (the last stdout line of pcl_spinrec_bench --task)."""
    p = subprocess.run([bench, "--task", json.dumps(task)], capture_output=True, text=True)
    lines = [l for l in p.stdout.splitlines() if l.strip()]
    if p.returncode != 0 or not lines:
        sys.exit("bench_parts_list: task failed (exit %d): %s\n%s" %
                 (p.returncode, json.dumps(task), p.stderr[-2000:]))
    out = json.loads(lines[-1])
    if "error" in out:
        sys.exit("bench_parts_list: " + out["error"])
    return out


def tally(cases):
    """found, missed, false over the cases' evaluations."""
    f = m = x = 0
    for c in cases:
        e = c["evaluation"]
        f += e["found"]
        m += e["missed"]
        x += e["false"]
    return f, m, x


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--out", default="bench/results/parts_list")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--resolution", type=float, default=1.0)
    a = ap.parse_args()
    bench = os.path.join(a.build, "bench", "harness", "pcl_spinrec_bench")
    base = {"dataset": "sim", "preset": "case1", "model": "carton", "seed": 1,
            "resolution_factor": a.resolution, "threads": a.threads, "runs": 1}
    one, parts, unstacked = [], [], []
    report = {"runs": a.runs, "threads": a.threads, "absent_models": ABSENT, "one": [],
              "parts": [], "unstacked": []}
    for r in range(a.runs):  # interleaved, so that machine noise hits both alike
        o = run_task(bench, dict(base, method="ours"))
        one.append(o["cases"][0]["runs"][0]["seconds"])
        report["one"].append(o)
        p = run_task(bench, dict(base, method="ours_parts", absent_models=ABSENT))
        parts.append(p["cases"][0]["counts"]["run_seconds"])
        report["parts"].append(p)
        u = run_task(bench, dict(base, method="ours_parts", absent_models=ABSENT,
                                 variant={"stack_comparisons": False}))
        unstacked.append(u["cases"][0]["counts"]["run_seconds"])
        report["unstacked"].append(u)
        print("run %d: carton alone %.2f s, 10 models as a parts list %.2f s (%.2f s with one "
              "comparison per model)" % (r + 1, one[-1], parts[-1], unstacked[-1]),
              file=sys.stderr)
    separate = run_task(bench, dict(base, method="ours", absent_models=ABSENT))
    report["separate"] = separate
    sep_seconds = sum(c["runs"][0]["seconds"] for c in separate["cases"])
    m1, mp = statistics.median(one), statistics.median(parts)
    mu = statistics.median(unstacked)
    u0 = report["unstacked"][0]
    p0 = report["parts"][0]
    preparations = p0["cases"][0]["counts"]["scene_preparations"]
    fp, mp_, xp = tally(p0["cases"])
    fs_, ms_, xs = tally(separate["cases"])
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "parts_list.json"), "w") as f:
        json.dump(report, f)
    md = ["# Parts list: 10 models against the case-1 scan", "",
          "`scripts/bench_parts_list.py --runs %d --threads %d --resolution %g`: the carton and "
          "%s (absent) against simulated case 1; medians of %d interleaved runs." %
          (a.runs, a.threads, a.resolution, ", ".join(ABSENT), a.runs), "",
          "| run | models | median s | x carton alone | scene preparations | found | missed | "
          "false |", "|---|---:|---:|---:|---:|---:|---:|---:|",
          "| carton alone (ours) | 1 | %.2f | 1.00 | 1 | %d | %d | %d |" %
          ((m1,) + tally(report["one"][0]["cases"])),
          "| parts list (ours_parts) | 10 | %.2f | %.2f | %d | %d | %d | %d |" %
          (mp, mp / m1, preparations, fp, mp_, xp),
          "| parts list, one comparison per model (stack_comparisons false) | 10 | %.2f | %.2f | "
          "%d | %d | %d | %d |" % ((mu, mu / m1, preparations) + tally(u0["cases"])),
          "| one at a time (ours, 1 run) | 10 | %.2f | %.2f | 10 | %d | %d | %d |" %
          (sep_seconds, sep_seconds / m1, fs_, ms_, xs), ""]
    md.append("Scene preparations with a stacked comparison (first run): %d, of %s models." % (
        len({c["counts"]["scene_preparation"] for c in p0["cases"]
             if c["counts"]["stacked_models"] > 1}),
        "+".join(str(n) for n in sorted(
            {c["counts"]["scene_preparation"]: c["counts"]["stacked_models"] for c in p0["cases"]
             if c["counts"]["stacked_models"] > 1}.values()))))
    md.append("")
    md.append("Per model (parts list, first run): " + ", ".join(
        "%s %d inst. (%d dropped by the competition)" %
        (c["case"], len(c["poses"]), c["counts"]["dropped_by_competition"]) for c in p0["cases"]))
    md.append("")
    with open(os.path.join(a.out, "parts_list.md"), "w") as f:
        f.write("\n".join(md))
    print("\n".join(md))


if __name__ == "__main__":
    main()
