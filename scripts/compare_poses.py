#!/usr/bin/env python3
"""Before/after check of a refactoring: every reported pose of a fixed list of benchmark tasks.

  scripts/compare_poses.py run BENCH_BINARY OUT.json   # runs the tasks (one run each, 2 threads)
  scripts/compare_poses.py compare BEFORE.json AFTER.json [--markdown FILE]

`run` calls `pcl_spinrec_bench --task` for each task of TASKS and keeps, per case, the instance
count, the poses (row-major 4x4, as the harness printed them) and the evaluation. `compare` prints
one row per case: instances before/after, whether the poses are bit for bit the same, and
otherwise the largest change of a pose entry. Exit code 1 when any case differs.
"""
import json
import subprocess
import sys

TASKS = [
    {"dataset": "sim", "preset": "case1", "model": "carton", "resolution_factor": 0.15,
     "method": "ours"},
    {"dataset": "sim", "preset": "case1", "model": "carton", "resolution_factor": 0.15,
     "method": "ours", "variant": {"planar_filter": True}},
    {"dataset": "sim", "preset": "case1", "model": "carton", "resolution_factor": 0.15,
     "method": "ours", "variant": {"coarse_level": 0}},
    {"dataset": "sim", "preset": "case1", "model": "carton", "resolution_factor": 0.15,
     "method": "core", "variant": {"resample": True}},
    {"dataset": "sim", "preset": "case2", "model": "jig", "resolution_factor": 0.15,
     "method": "ours"},
    {"dataset": "sim", "preset": "case3", "model": "force_feedback_device",
     "resolution_factor": 0.1, "method": "ours"},
    {"dataset": "milk", "method": "ours"},
    {"dataset": "chef", "method": "ours"},
    {"dataset": "ycb", "method": "ours"},
    {"dataset": "bunny", "first": 0, "limit": 10, "method": "ours"},
] + [
    {"dataset": "generalization", "scene_seed": k, "resolution_factor": 0.5, "method": "ours"}
    for k in (1, 2, 3, 4, 31, 32, 33, 34)
]


def label(task):
    keys = [task["dataset"]]
    for k in ("preset", "scene_seed"):
        if k in task:
            keys.append(str(task[k]))
    keys.append(task["method"])
    if task.get("variant"):
        keys.append(json.dumps(task["variant"], sort_keys=True))
    return " ".join(keys)


def run(binary, out):
    results = {}
    for task in TASKS:
        t = dict(task, runs=1, threads=2)
        p = subprocess.run([binary, "--task", json.dumps(t)], capture_output=True, text=True)
        lines = [l for l in p.stdout.splitlines() if l.startswith("{")]
        final = json.loads(lines[-1]) if lines else {"error": p.stderr[-400:]}
        cases = {}
        for c in final.get("cases", []):
            cases[c["case"]] = {"instances": c["evaluation"].get("instances"),
                                "found": c["evaluation"].get("found"),
                                "false": c["evaluation"].get("false"),
                                "poses": c.get("poses"),
                                "seconds": c["runs"][0]["seconds"] if c.get("runs") else None}
        results[label(task)] = {"cases": cases, "error": final.get("error")}
        print(label(task), {k: (v["instances"], v["found"]) for k, v in cases.items()},
              file=sys.stderr)
    with open(out, "w") as f:
        json.dump(results, f, indent=1)


def compare(before_path, after_path, markdown=None):
    before = json.load(open(before_path))
    after = json.load(open(after_path))
    rows = ["| task | case | instances before | after | found before | after | poses |",
            "|---|---|---|---|---|---|---|"]
    differ = 0
    for task, b in before.items():
        a = after.get(task, {"cases": {}})
        for case, bc in b["cases"].items():
            ac = a["cases"].get(case)
            if ac is None:
                rows.append(f"| {task} | {case} | {bc['instances']} | missing | | | |")
                differ += 1
                continue
            if bc["poses"] == ac["poses"]:
                verdict = "bit for bit"
            elif len(bc["poses"] or []) == len(ac["poses"] or []):
                diff = max((abs(x - y) for pb, pa in zip(bc["poses"], ac["poses"])
                            for x, y in zip(pb, pa)), default=0.0)
                verdict = f"moved (max entry change {diff:.3g})"
                differ += 1
            else:
                verdict = "different instances"
                differ += 1
            rows.append(f"| {task} | {case} | {bc['instances']} | {ac['instances']} | "
                        f"{bc['found']} | {ac['found']} | {verdict} |")
    text = "\n".join(rows) + "\n"
    print(text)
    if markdown:
        open(markdown, "w").write(text)
    return 1 if differ else 0


if __name__ == "__main__":
    if len(sys.argv) >= 4 and sys.argv[1] == "run":
        run(sys.argv[2], sys.argv[3])
    elif len(sys.argv) >= 4 and sys.argv[1] == "compare":
        md = sys.argv[sys.argv.index("--markdown") + 1] if "--markdown" in sys.argv else None
        sys.exit(compare(sys.argv[2], sys.argv[3], md))
    else:
        print(__doc__)
        sys.exit(2)
