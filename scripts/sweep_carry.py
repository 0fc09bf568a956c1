#!/usr/bin/env python3
"""Carry a sweep store's runs in progress to the next machine (docs/sweeps.md, "Runs in progress
across machines").

A run killed mid-way resumes from <store>/artifacts/<id>/resume.ckpt, but artifacts/ is not
committed, so a session that ends on one machine and goes on on a fresh one would start those
runs over. `save` copies each unfinished run's resume file and build ledger into
<store>/carry/<id>/ (commit that folder); `restore`, on the next machine before the sweep starts,
copies them back into artifacts/<id>/ and removes carry/ (commit the removal).

    scripts/sweep_carry.py save STORE       # at the end of a session, then git add STORE/carry
    scripts/sweep_carry.py restore STORE    # before `shoal sweep`, then git rm -r STORE/carry

A run whose record is already in <store>/runs/ is finished: save skips it and restore drops it.
restore never replaces a resume file that is already in artifacts/ (the same machine's is at
least as new). Prints one line per run it copied or skipped.
"""
import os
import shutil
import sys

FILES = ["resume.ckpt", "builds.txt"]


def finished(store, run_id):
    return os.path.exists(os.path.join(store, "runs", run_id + ".json"))


def run_ids(folder):
    if not os.path.isdir(folder):
        return []
    return sorted(d for d in os.listdir(folder) if os.path.isdir(os.path.join(folder, d)))


def copy_files(src, dst):
    os.makedirs(dst, exist_ok=True)
    for name in FILES:
        if os.path.exists(os.path.join(src, name)):
            shutil.copy2(os.path.join(src, name), os.path.join(dst, name))


def save(store):
    carry = os.path.join(store, "carry")
    # The carried set is exactly the runs in progress now: older entries go.
    if os.path.isdir(carry):
        shutil.rmtree(carry)
    saved = 0
    for run_id in run_ids(os.path.join(store, "artifacts")):
        src = os.path.join(store, "artifacts", run_id)
        if finished(store, run_id) or not os.path.exists(os.path.join(src, "resume.ckpt")):
            continue
        copy_files(src, os.path.join(carry, run_id))
        print(f"saved {run_id}")
        saved += 1
    print(f"{saved} run(s) in progress carried in {carry}")
    return 0


def restore(store):
    carry = os.path.join(store, "carry")
    for run_id in run_ids(carry):
        dst = os.path.join(store, "artifacts", run_id)
        if finished(store, run_id):
            print(f"dropped {run_id} (its record is stored)")
        elif os.path.exists(os.path.join(dst, "resume.ckpt")):
            print(f"kept {run_id} (artifacts/ has a resume file already)")
        else:
            copy_files(os.path.join(carry, run_id), dst)
            print(f"restored {run_id}")
    if os.path.isdir(carry):
        shutil.rmtree(carry)
    return 0


def main(argv):
    if len(argv) != 3 or argv[1] not in ("save", "restore"):
        print("usage: sweep_carry.py save|restore STORE", file=sys.stderr)
        return 2
    store = argv[2]
    if not os.path.isdir(store):
        print(f"sweep_carry.py: store '{store}' is not a folder", file=sys.stderr)
        return 2
    return save(store) if argv[1] == "save" else restore(store)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
