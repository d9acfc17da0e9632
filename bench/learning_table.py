#!/usr/bin/python3
"""The tables of bench/learning.sh from its evaluation folders.

Usage: bench/learning_table.py OUT

OUT/runs/<variant>-s<seed>/eval-<untrained|trained>-<train|zeroshot>/ each hold an `lcpr eval`
output (results.json, descriptors.npy, database_positions.npy, query_positions.npy). Writes to
stdout, as Markdown:
1. Recall@1 / @5 and max F1 of every variant, untrained and trained, on the test queries of the
   training city and of the zero-shot city: the mean over the seeds, their spread (min..max) and a
   95 % bootstrap interval of the seed mean (queries resampled with replacement, 2000 times, the
   same draw for every seed);
2. the occlusion table of the trained networks (each camera blacked out, the LiDAR range image a
   quarter occluded) on the training city, mean R@1 over the seeds.
Per-query correctness is recomputed from the descriptors (the nearest database descriptors in
L2, correct when one of the N lies within 9 m), so the bootstrap needs no other output.
"""
import json
import os
import re
import sys

import numpy as np

RADIUS_M = 9.0
BOOTSTRAP = 2000


def correct_at(db, q, db_xy, q_xy, ns):
    """correct[n][i]: query i has a database descriptor within 9 m among its n nearest."""
    d2 = (q * q).sum(1)[:, None] - 2.0 * q @ db.T + (db * db).sum(1)[None, :]
    order = np.argsort(d2, axis=1, kind="stable")[:, : max(ns)]
    geo = np.linalg.norm(db_xy[order] - q_xy[:, None, :], axis=2) <= RADIUS_M
    has_positive = (np.linalg.norm(db_xy[None, :, :] - q_xy[:, None, :], axis=2) <= RADIUS_M).any(1)
    out = {n: geo[:, :n].any(1) for n in ns}
    return out, has_positive


def load_eval(folder):
    with open(os.path.join(folder, "results.json")) as f:
        doc = json.load(f)
    model = doc["models"][0]
    desc = np.load(os.path.join(folder, doc["files"]["descriptors"][model["label"]])).astype(np.float64)
    db_xy = np.load(os.path.join(folder, "database_positions.npy"))
    q_xy = np.load(os.path.join(folder, "query_positions.npy"))
    n_db = db_xy.shape[0]
    experiments = {}
    for e in model["experiments"]:
        if not e["applicable"]:
            continue
        a, b = e["descriptor_rows"]
        hits, has_pos = correct_at(desc[:n_db], desc[a:b], db_xy, q_xy, (1, 5))
        experiments[e["id"]] = {
            "label": e["label"],
            "kind": e["kind"],
            "camera": e.get("camera"),
            "r1": hits[1][has_pos],
            "r5": hits[5][has_pos],
            "max_f1": e["metrics"]["max_f1_sweep"],
            "reported_r1": e["metrics"]["recall_at_n_percent"]["1"],
        }
    return experiments


def bootstrap_mean(per_seed, rng):
    """95 % interval of the mean over seeds of the per-query mean, queries resampled together."""
    m = np.stack(per_seed).astype(np.float64)  # seeds x queries
    n = m.shape[1]
    idx = rng.integers(0, n, size=(BOOTSTRAP, n))
    means = m[:, idx].mean(axis=2).mean(axis=0)
    return np.percentile(means, 2.5) * 100.0, np.percentile(means, 97.5) * 100.0


def main():
    out = sys.argv[1]
    runs = {}
    for name in sorted(os.listdir(os.path.join(out, "runs"))):
        m = re.fullmatch(r"(lcpr(?:-i|-l)?)-s(\d+)", name)
        if not m:
            continue
        for ev in sorted(os.listdir(os.path.join(out, "runs", name))):
            e = re.fullmatch(r"eval-(untrained|trained)-(train|zeroshot)", ev)
            if e and os.path.exists(os.path.join(out, "runs", name, ev, "results.json")):
                key = (m.group(1), e.group(1), e.group(2))
                runs.setdefault(key, {})[int(m.group(2))] = load_eval(os.path.join(out, "runs", name, ev))
    rng = np.random.default_rng(0)
    print("| variant | weights | city | seeds | R@1 mean (min..max) [95 % CI] | R@5 mean | max F1 mean |")
    print("|---|---|---|---|---|---|---|")
    for variant in ("lcpr", "lcpr-i", "lcpr-l"):
        for city in ("train", "zeroshot"):
            for state in ("untrained", "trained"):
                seeds = runs.get((variant, state, city))
                if not seeds:
                    continue
                base = [s["baseline"] for s in seeds.values() if "baseline" in s]
                if len(base) != len(seeds):
                    continue
                r1 = [100.0 * b["r1"].mean() for b in base]
                r5 = [100.0 * b["r5"].mean() for b in base]
                f1 = [b["max_f1"] for b in base]
                lo, hi = bootstrap_mean([b["r1"] for b in base], rng)
                print(
                    f"| {variant} | {state} | {'training city' if city == 'train' else 'zero-shot city'} | "
                    f"{len(base)} | {np.mean(r1):.2f} ({min(r1):.2f}..{max(r1):.2f}) [{lo:.2f}, {hi:.2f}] | "
                    f"{np.mean(r5):.2f} | {np.mean(f1):.4f} |"
                )
    print()
    print("Occlusion, trained networks, training city: mean R@1 over the seeds")
    print()
    ids, labels = None, {}
    rows = []
    for variant in ("lcpr", "lcpr-i", "lcpr-l"):
        seeds = runs.get((variant, "trained", "train"))
        if not seeds:
            continue
        for per_seed in seeds.values():
            for i, e in per_seed.items():
                labels[i] = e["label"]
        if ids is None:
            ids = [i for i in next(iter(seeds.values())) if i != "baseline"]
        cells = []
        for i in ["baseline"] + ids:
            vals = [100.0 * s[i]["r1"].mean() for s in seeds.values() if i in s]
            cells.append(f"{np.mean(vals):.2f}" if vals else "n/a (branch absent)")
        rows.append(f"| {variant} | " + " | ".join(cells) + " |")
    if ids is not None:
        print("| variant | as recorded | " + " | ".join(labels[i] for i in ids) + " |")
        print("|---|" + "---|" * (len(ids) + 1))
        print("\n".join(rows))


if __name__ == "__main__":
    main()
