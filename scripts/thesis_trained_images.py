#!/usr/bin/env python3
"""How much of the thesis table's gap the held-out digits explain (docs/world_model.md).

For every run of a worldmodel sweep store whose trained model is kept (<store>/artifacts/<id>/
model.ckpt), plans the record's games again on the held-out images (the record's own evaluation:
the success must come out the same, a check that the model is the record's) and then the same
games' seeds on the images the model trained on (`shoal worldmodel eval --images trained`).
Writes <store>/trained_images.csv (game, h_max, seed, record, held_out, trained, difference) and
prints it as a Markdown table. Runs already in the CSV are not evaluated again.

    SHOAL=build/release/apps/shoal SHOAL_MNIST_DIR=data/mnist \\
        scripts/thesis_trained_images.py [STORE] [--threads N]
"""
import csv
import glob
import json
import os
import subprocess
import sys
import tempfile

FIELDS = ["id", "game", "h_max", "seed", "games", "record", "held_out", "trained", "difference"]


def evaluate(shoal, ckpt, games, seed, images, threads):
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([shoal, "worldmodel", "eval", "--checkpoint", ckpt, "--out", out,
                        "--games", str(games), "--seed", str(seed), "--nmi-sequences", "0",
                        "--threads", str(threads), "--images", images],
                       check=True, stdout=subprocess.DEVNULL)
        return json.load(open(os.path.join(out, "eval.json")))["success"]


def in_table_order(rows):
    return sorted(rows.values(), key=lambda x: (x["game"] != "complex", int(x["h_max"]),
                                                int(x["seed"])))


def write_csv(path, rows):
    """Through a temporary file, so that a kill leaves the old CSV or the new one."""
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, FIELDS)
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, path)


def main():
    args = sys.argv[1:]
    threads = 1
    if "--threads" in args:
        i = args.index("--threads")
        threads = int(args[i + 1])
        del args[i:i + 2]
    store = args[0] if args else "docs/results/seed000/full"
    shoal = os.environ.get("SHOAL", "build/release/apps/shoal")
    path = os.path.join(store, "trained_images.csv")
    rows = {}
    if os.path.exists(path):
        rows = {r["id"]: r for r in csv.DictReader(open(path))}
    for rec_path in sorted(glob.glob(os.path.join(store, "runs", "*.json"))):
        r = json.load(open(rec_path))
        ckpt = os.path.join(store, "artifacts", r["id"], "model.ckpt")
        if r["id"] in rows or not os.path.exists(ckpt):
            continue
        m = r["metrics"]
        games = r["params"].get("eval_games", 500)
        held = evaluate(shoal, ckpt, games, r["seed"], "held-out", threads)
        if held != m["success"]:
            sys.exit(f"{ckpt}: planning again on the held-out images gives {held}, its record "
                     f"says {m['success']}: not the record's model")
        trained = evaluate(shoal, ckpt, games, r["seed"], "trained", threads)
        rows[r["id"]] = {"id": r["id"], "game": m["game"], "h_max": m["h_max"], "seed": r["seed"],
                         "games": games, "record": m["success"], "held_out": held,
                         "trained": trained, "difference": round(trained - held, 6)}
        print(f"{m['game']} h_max {m['h_max']} seed {r['seed']}: held-out {held:.3f}, "
              f"trained {trained:.3f}", file=sys.stderr)
        write_csv(path, in_table_order(rows))
    print("| game | h_max | seed | held-out digits (the record) | trained-on digits | difference |")
    print("|---|---|---|---|---|---|")
    for x in in_table_order(rows):
        print(f"| {x['game']} | {x['h_max']} | {x['seed']} | {float(x['held_out']):.3f} | "
              f"{float(x['trained']):.3f} | {float(x['difference']):+.3f} |")


if __name__ == "__main__":
    main()
