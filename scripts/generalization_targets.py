#!/usr/bin/env python3
"""Where the targets of a generalization run that ours missed were lost. For each target the
harness records (first run) the correspondences on it and the correct ones among them (model
sample mapped by the ground truth within 2 d of the scene sample), and what verification makes
of the true pose itself ("truth_pose": Eq. (2) valid fraction, normal spread, free-space
violations, lines of sight, surface continuation). Each missed target is put in the first class
that applies:
  few correct     fewer than --min-correct correct correspondences (matching lost it)
  truth rejected  the true pose fails verification itself (valid fraction, spread, free space)
  truth unseen    it passes, but the line-of-sight test would reject it
  truth continued it passes, but the surface-continuation test would reject it
  not reached     correspondences and true pose pass: no hypothesis came near (grouping)
Usage: scripts/generalization_targets.py generalization.json [--list]
       [--see-through 0.015] [--violations 0.25] [--continuation 0.03]"""
import argparse
import collections
import json


def classify(t, a):
    tp = t.get("truth_pose")
    correct = t.get("correspondences_correct")
    if tp is None or correct is None:
        return "not recorded"
    if correct < a.min_correct:
        return "few correct"
    if not tp["accepted"]:
        return "truth rejected"
    pairs = max(1, tp["pairs"])
    if (tp["surface_behind"] > a.see_through * pairs
            or tp["surface_behind"] + tp["unseen"] > a.violations * pairs):
        return "truth unseen"
    if tp["continuation"] > a.continuation:
        return "truth continued"
    return "not reached"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("report")
    ap.add_argument("--list", action="store_true", help="one line per missed target")
    ap.add_argument("--min-correct", type=int, default=3)
    ap.add_argument("--see-through", type=float, default=0.015)
    ap.add_argument("--violations", type=float, default=0.25)
    ap.add_argument("--continuation", type=float, default=0.03)
    a = ap.parse_args()
    report = json.load(open(a.report))
    classes = collections.Counter()
    per_object = collections.defaultdict(collections.Counter)
    found_stats = []
    see_through = []  # of every target's true pose: surface behind / valid pairs
    for row in report["rows"]:
        if not row["label"].endswith("/ours"):
            continue
        for case in row["cases"]:
            e = case["evaluation"]
            obj = case["case"].split("/")[1]
            for t in e.get("targets", []):
                tp = t.get("truth_pose")
                if tp:
                    see_through.append(tp["surface_behind"] / max(1, tp["pairs"]))
                if t["found"]:
                    if tp:
                        found_stats.append((t.get("correspondences_correct", 0), tp["valid_fraction"]))
                    continue
                c = classify(t, a)
                classes[c] += 1
                per_object[obj][c] += 1
                if a.list:
                    vf = f'{tp["valid_fraction"]:.3f}' if tp else "-"
                    sp = f'{tp["normal_spread"]:.2f}' if tp else "-"
                    co = f'{tp["continuation"]:.3f}' if tp else "-"
                    print(f'{case["case"]:40s} {c:16s} on {t.get("correspondences_on_target", "-"):>5} '
                          f'correct {t.get("correspondences_correct", "-"):>4}  valid {vf} '
                          f'spread {sp} cont {co}  | {case.get("note", "")[:60]}')
    missed = sum(classes.values())
    print(f"missed targets: {missed}")
    for c, n in classes.most_common():
        print(f"  {c:16s} {n}")
    print("per object (missed): " + "; ".join(
        f"{o}: " + ", ".join(f"{c} {n}" for c, n in cs.most_common())
        for o, cs in sorted(per_object.items())))
    if see_through:
        s = sorted(see_through)
        print(f"true poses, see-through / valid pairs: median {s[len(s) // 2]:.3f}, 90% "
              f"{s[int(0.9 * len(s))]:.3f}, max {s[-1]:.3f}; above {a.see_through}: "
              f"{sum(x > a.see_through for x in s)} of {len(s)}")
    if found_stats:
        cs = sorted(x[0] for x in found_stats)
        vs = sorted(x[1] for x in found_stats)
        print(f"found targets: {len(found_stats)}; correct correspondences median {cs[len(cs) // 2]}"
              f" (min {cs[0]}); true-pose valid fraction median {vs[len(vs) // 2]:.3f} (min {vs[0]:.3f})")


if __name__ == "__main__":
    main()
