#!/usr/bin/env python3
"""How much of the thesis table's gap the held-out digits explain (docs/world_model.md).

For every run of a worldmodel sweep store whose trained model is kept (<store>/artifacts/<id>/
model.ckpt), plans the record's games again on the held-out images (the record's own evaluation:
the success must come out the same, a check that the model is the record's) and then the same
games' seeds on the images the model trained on (`shoal worldmodel eval --images trained`).
Writes <store>/trained_images.csv (game, h_max, seed, record, held_out, trained, difference) and
<store>/by_distance.csv (the same games split by the start's shortest distance to the goal: id,
game, h_max, seed, images, distance, games, successes; 0 = unreachable), and prints the first as
a Markdown table. Runs already in both CSVs are not evaluated again.

    SHOAL=build/release/apps/shoal SHOAL_MNIST_DIR=data/mnist \\
        scripts/thesis_trained_images.py [STORE] [--threads N]

(by_distance.csv needs a build of 9e01a35 or later, whose eval.json has by_distance.)
"""
import csv
import glob
import json
import os
import subprocess
import sys
import tempfile

FIELDS = ["id", "game", "h_max", "seed", "games", "record", "held_out", "trained", "difference"]


DISTANCE_FIELDS = ["id", "game", "h_max", "seed", "images", "distance", "games", "successes"]


def evaluate(shoal, ckpt, games, seed, images, threads):
    """The eval.json of `shoal worldmodel eval` (success, by_distance, ...)."""
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([shoal, "worldmodel", "eval", "--checkpoint", ckpt, "--out", out,
                        "--games", str(games), "--seed", str(seed), "--nmi-sequences", "0",
                        "--threads", str(threads), "--images", images],
                       check=True, stdout=subprocess.DEVNULL)
        return json.load(open(os.path.join(out, "eval.json")))


def in_table_order(rows):
    return sorted(rows.values(), key=lambda x: (x["game"] != "complex", int(x["h_max"]),
                                                int(x["seed"])))


def write_csv(path, rows, fields=FIELDS):
    """Through a temporary file, so that a kill leaves the old CSV or the new one."""
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fields)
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
    dist_path = os.path.join(store, "by_distance.csv")
    rows, dist_rows = {}, []
    if os.path.exists(path):
        rows = {r["id"]: r for r in csv.DictReader(open(path))}
    if os.path.exists(dist_path):
        dist_rows = list(csv.DictReader(open(dist_path)))
    have_distances = {r["id"] for r in dist_rows}
    for rec_path in sorted(glob.glob(os.path.join(store, "runs", "*.json"))):
        r = json.load(open(rec_path))
        ckpt = os.path.join(store, "artifacts", r["id"], "model.ckpt")
        if (r["id"] in rows and r["id"] in have_distances) or not os.path.exists(ckpt):
            continue
        m = r["metrics"]
        games = r["params"].get("eval_games", 500)
        held = evaluate(shoal, ckpt, games, r["seed"], "held-out", threads)
        if held["success"] != m["success"]:
            sys.exit(f"{ckpt}: planning again on the held-out images gives {held['success']}, "
                     f"its record says {m['success']}: not the record's model")
        trained = evaluate(shoal, ckpt, games, r["seed"], "trained", threads)
        rows[r["id"]] = {"id": r["id"], "game": m["game"], "h_max": m["h_max"], "seed": r["seed"],
                         "games": games, "record": m["success"], "held_out": held["success"],
                         "trained": trained["success"],
                         "difference": round(trained["success"] - held["success"], 6)}
        dist_rows = [x for x in dist_rows if x["id"] != r["id"]]
        for images, ev in (("held-out", held), ("trained", trained)):
            for d, n, ok in ev["by_distance"]:
                dist_rows.append({"id": r["id"], "game": m["game"], "h_max": m["h_max"],
                                  "seed": r["seed"], "images": images, "distance": d,
                                  "games": n, "successes": ok})
        print(f"{m['game']} h_max {m['h_max']} seed {r['seed']}: held-out {held['success']:.3f}, "
              f"trained {trained['success']:.3f}", file=sys.stderr)
        write_csv(path, in_table_order(rows))
        order = {x["id"]: i for i, x in enumerate(in_table_order(rows))}
        dist_rows.sort(key=lambda x: (order[x["id"]], x["images"] != "held-out",
                                      int(x["distance"]) == 0, int(x["distance"])))
        write_csv(dist_path, dist_rows, DISTANCE_FIELDS)
    print("| game | h_max | seed | held-out digits (the record) | trained-on digits | difference |")
    print("|---|---|---|---|---|---|")
    for x in in_table_order(rows):
        print(f"| {x['game']} | {x['h_max']} | {x['seed']} | {float(x['held_out']):.3f} | "
              f"{float(x['trained']):.3f} | {float(x['difference']):+.3f} |")


if __name__ == "__main__":
    main()
