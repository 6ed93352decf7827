#!/usr/bin/python3
"""Fingerprints of the history of the refactor's test scenes (a change that should not move any
result must leave every line the same).

    /usr/bin/python3 tools/history_fingerprint.py [build/kessler] [--save DIR] [--compare DIR] [--options "..."]

Runs `runs/collision.opts` (whole), `runs/oblique_small.opts` (300 steps, lattice and bonded),
the default scene (0.3 us) and the 10k benchmark (300 steps), and prints the sha256 of each
history.csv. --save DIR keeps the files; --compare DIR checks them byte for byte against a saved
set and names the first line that differs.
"""
import argparse
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "bench"))


def cases():
    import particle_rate  # the 10k benchmark's scene, as the benchmark builds it
    bench = particle_rate.scene_options(*particle_rate.SIZES["10k"][:2])
    runs = os.path.join(REPO, "runs")
    return {
        "collision": ["-options_file", f"{runs}/collision.opts"],
        "oblique_lattice": ["-options_file", f"{runs}/oblique_small.opts", "-kessler_max_steps", "300"],
        "oblique_bonded": ["-options_file", f"{runs}/oblique_small.opts", "-kessler_max_steps", "300",
                           "-kessler_element_volume", "bonded"],
        "default_0.3us": ["-options_file", f"{runs}/default.opts", "-ts_max_time", "0.3"],
        "bench10k": bench + ["-ts_max_time", "1000", "-kessler_max_steps", "300",
                             "-kessler_history_interval", "20"],
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("kessler", nargs="?", default=os.path.join(REPO, "build", "kessler"))
    ap.add_argument("--save", help="directory to keep the history files in")
    ap.add_argument("--compare", help="directory of saved history files to compare with")
    ap.add_argument("--only", help="comma-separated case names")
    ap.add_argument("--options", default="", help="kessler options added to every case (e.g. a new option at its old value)")
    args = ap.parse_args()
    names = cases()
    if args.only:
        names = {k: v for k, v in names.items() if k in args.only.split(",")}
    differ = 0
    for name, opts in names.items():
        with tempfile.TemporaryDirectory() as work:
            out = os.path.join(work, "out")
            cmd = [args.kessler] + opts + args.options.split() + ["-kessler_output_dir", out, "-kessler_progress_interval", "0"]
            r = subprocess.run(cmd, cwd=work, capture_output=True, text=True)
            if r.returncode != 0:
                print(f"{name}: exit {r.returncode}\n{r.stderr[-2000:]}")
                differ += 1
                continue
            hist = os.path.join(out, "history.csv")
            with open(hist, "rb") as f:
                data = f.read()
            digest = hashlib.sha256(data).hexdigest()[:16]
            verdict = ""
            if args.compare:
                with open(os.path.join(args.compare, f"{name}.csv"), "rb") as f:
                    ref = f.read()
                if ref == data:
                    verdict = "  identical"
                else:
                    differ += 1
                    a, b = ref.decode().splitlines(), data.decode().splitlines()
                    line = next((i for i in range(min(len(a), len(b))) if a[i] != b[i]), min(len(a), len(b)))
                    verdict = f"  DIFFERS from line {line + 1} ({len(a)} lines saved, {len(b)} now)"
            if args.save:
                os.makedirs(args.save, exist_ok=True)
                shutil.copy(hist, os.path.join(args.save, f"{name}.csv"))
            print(f"{name:16s} {digest}{verdict}", flush=True)
    sys.exit(1 if differ else 0)


if __name__ == "__main__":
    main()
