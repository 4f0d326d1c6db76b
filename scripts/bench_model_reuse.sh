#!/usr/bin/env bash
# Model reuse (issue 24): the 10 Stanford bunny scans recognized (a) by 10 separate runs of
# pcl_spinrec_recognize, each preparing the model, and (b) by one run with --scene given 10
# times, the model prepared once; then (c) a run with --model-cache that prepares the model and
# writes it, and (d) one that loads it. Each of (a)-(d) --runs times (default 3), 2 threads;
# medians and ratios to bench/results/model_reuse.{md,json}.
# Usage: scripts/bench_model_reuse.sh [--build DIR] [--data DIR] [--runs N] [--out DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build" data="$root/../shared/data" runs=3 out="$root/bench/results"
while [ $# -gt 0 ]; do
  case $1 in
    --build) build=$2; shift 2 ;;
    --data) data=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    *) echo "bench_model_reuse.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
app="$build/apps/pcl_spinrec_recognize"
bunny="$data/stanford_bunny_scans"
[ -x "$app" ] || { echo "bench_model_reuse.sh: no $app (build it first)" >&2; exit 2; }
[ -f "$bunny/reconstruction/bun_zipper.ply" ] || { echo "bench_model_reuse.sh: no bunny data under $data" >&2; exit 2; }
model="$bunny/reconstruction/bun_zipper.ply"
scans=()
for s in bun000 bun045 bun090 bun180 bun270 bun315 chin ear_back top2 top3; do scans+=("$bunny/data/$s.ply"); done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$out"
now() { date +%s.%N; }
log="$work/log.tsv"
: > "$log"
for ((r = 1; r <= runs; r++)); do
  echo "run $r of $runs ..." >&2
  t0=$(now)
  for k in "${!scans[@]}"; do
    "$app" --model "$model" --scene "${scans[$k]}" --threads 2 --quiet --out "$work/separate/$k" > /dev/null || true
  done
  t1=$(now)
  args=()
  for s in "${scans[@]}"; do args+=(--scene "$s"); done
  "$app" --model "$model" "${args[@]}" --threads 2 --quiet --out "$work/one" > /dev/null || true
  t2=$(now)
  rm -rf "$work/cache"
  "$app" --model "$model" --scene "${scans[0]}" --threads 2 --quiet --model-cache "$work/cache" --out "$work/write" > /dev/null || true
  "$app" --model "$model" --scene "${scans[0]}" --threads 2 --quiet --model-cache "$work/cache" --out "$work/read" > /dev/null || true
  python3 - "$work" "$t0" "$t1" "$t2" >> "$log" <<'PY'
import json, sys
work, t0, t1, t2 = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
w = json.load(open(f"{work}/write/result.json"))
rd = json.load(open(f"{work}/read/result.json"))
same = all(json.load(open(f"{work}/separate/{k}/result.json"))["instances"] ==
           json.load(open(f"{work}/one/{s}/result.json"))["instances"]
           for k, s in enumerate(["bun000", "bun045", "bun090", "bun180", "bun270", "bun315",
                                   "chin", "ear_back", "top2", "top3"]))
print("\t".join(str(x) for x in [t1 - t0, t2 - t1, w["timings_s"]["model preparation"],
                                 rd["timings_s"].get("model cache load", float("nan")),
                                 rd["model_preparation"]["cache_loaded"], same,
                                 w["instances"] == rd["instances"]]))
PY
done
python3 - "$log" "$out" "$runs" "$(git -C "$root" rev-parse --short HEAD)" <<'PY'
import json, statistics, sys
log, out, runs, commit = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
rows = [l.rstrip("\n").split("\t") for l in open(log) if l.strip()]
sep = [float(r[0]) for r in rows]
one = [float(r[1]) for r in rows]
prep = [float(r[2]) for r in rows]
load = [float(r[3]) for r in rows]
m = statistics.median
res = {"commit": commit, "runs": runs, "threads": 2,
       "separate_runs_s": sep, "one_run_s": one, "model_preparation_s": prep, "cache_load_s": load,
       "median_separate_s": m(sep), "median_one_run_s": m(one),
       "ratio_one_to_separate": m(one) / m(sep),
       "median_model_preparation_s": m(prep), "median_cache_load_s": m(load),
       "ratio_load_to_preparation": m(load) / m(prep),
       "cache_loaded": all(r[4] == "True" for r in rows),
       "same_instances_one_vs_separate": all(r[5] == "True" for r in rows),
       "same_instances_cache_vs_prepared": all(r[6] == "True" for r in rows)}
json.dump(res, open(f"{out}/model_reuse.json", "w"), indent=1)
md = f"""# Model reuse (issue 24): the 10 bunny scans, medians of {runs} runs, 2 threads ({commit})

Command: `scripts/bench_model_reuse.sh --runs {runs}`

| measurement | median | ratio |
|---|---|---|
| 10 separate runs of pcl_spinrec_recognize (model prepared 10 times) | {m(sep):.2f} s | 1 |
| one run with --scene x 10 (model prepared once) | {m(one):.2f} s | {m(one)/m(sep):.3f} |
| model preparation of a first run (resampling + spin images, timings_s) | {m(prep)*1000:.1f} ms | 1 |
| loading it from --model-cache (timings_s["model cache load"]) | {m(load)*1000:.1f} ms | {m(load)/m(prep):.3f} |

Same instances (poses in result.json) in the one run as in the separate runs: {res['same_instances_one_vs_separate']};
from the cached model as from the prepared one: {res['same_instances_cache_vs_prepared']}.
"""
open(f"{out}/model_reuse.md", "w").write(md)
print(md)
PY
