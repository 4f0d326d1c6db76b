#!/usr/bin/env python3
"""How well each per-instance feature of our instances separates true from false ones on a
generalization run (pcl_spinrec_bench --suite generalization writes the features of every
instance of ours under "detections"): average precision when instances are ranked by the
feature alone, and the medians of true and false instances. With --threshold FEATURE, the recall
and false instances per scene left when instances above each of --values are dropped.
Usage: scripts/generalization_features.py generalization.json [--threshold continuation
       --values 0.01,0.015,0.03]"""
import argparse
import json
import statistics


def features(f):
    facing = max(1, f["facing"])
    visible = max(1, f["facing"] - f["occluded"])
    return {
        "score": f["score"],
        "explained_visible": f["facing_matched"] / visible,
        "-contradicted": -(f["surface_behind"] + f["unseen"]) / facing,
        "-see_through": -f["surface_behind"] / facing,
        "-shared_with_better": -f["shared_with_better"],
        "normal_spread": f["normal_spread"],
        "inlier_fraction": f["inlier_fraction"],
        "-continuation": -f["continued"] / max(1, f.get("matched_scene_samples", f["scene_inliers"])),
    }


def average_precision(ranked, positives):
    """PASCAL VOC all-points AP of (value, is_true) pairs, highest value first."""
    ranked = sorted(ranked, key=lambda x: -x[0])
    points, tp = [], 0
    for k, (_, true) in enumerate(ranked, 1):
        tp += true
        points.append((tp / positives, tp / k))
    ap, previous = 0.0, 0.0
    for k, (recall, _) in enumerate(points):
        ap += (recall - previous) * max(p for _, p in points[k:])
        previous = recall
    return ap


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("report")
    ap.add_argument("--threshold")
    ap.add_argument("--values", default="0.005,0.01,0.015,0.02,0.03,0.05")
    a = ap.parse_args()
    report = json.load(open(a.report))
    dets, positives, scenes = [], 0, set()
    for row in report["rows"]:
        if not row["label"].endswith("/ours"):
            continue
        for case in row["cases"]:
            e = case["evaluation"]
            scenes.add(case["case"].split("/")[0])
            positives += e["found"] + e["missed"]
            for d in e["detections"]:
                if d["label"] == "ignored" or "features" not in d:
                    continue
                f = dict(d["features"], score=d["score"])
                dets.append((features(f), d["label"] == "true"))
    n_true = sum(t for _, t in dets)
    print(f"{len(dets)} instances, {n_true} true, {positives} targets, {len(scenes)} scenes")
    for name in dets[0][0] if dets else []:
        values = [(f[name], t) for f, t in dets]
        true = [v for v, t in values if t] or [float("nan")]
        false = [v for v, t in values if not t] or [float("nan")]
        print(f"{name:22s} AP {average_precision(values, positives):.3f}  median true "
              f"{statistics.median(true):.4f}  false {statistics.median(false):.4f}")
    if a.threshold:
        for limit in (float(v) for v in a.values.split(",")):
            kept = [t for f, t in dets if -f["-" + a.threshold] <= limit]
            tp = sum(kept)
            print(f"{a.threshold} <= {limit}: recall {tp}/{positives} = {100 * tp / positives:.1f}%,"
                  f" {(len(kept) - tp) / len(scenes):.2f} false per scene")


if __name__ == "__main__":
    main()
