"""Helpers for kessler's whole-program tests: run the program, read its outputs."""
import csv
import json
import os
import shutil
import subprocess
import sys

import numpy as np


class Kessler:
    def __init__(self, exe, runs, workdir):
        self.exe = exe
        self.runs = runs
        # One folder per test process, so concurrent runs of a test never share outputs.
        self.workdir = os.path.join(workdir, f"pid{os.getpid()}")
        os.makedirs(self.workdir, exist_ok=True)

    def run(self, name, args, expect=0, mpi=1, timeout=900, fresh=True):
        """Run kessler with args (a list) into workdir/name; return (output dir, stdout+stderr).
        fresh: start from an empty output folder (False: keep what is there, e.g. to restart)."""
        out = os.path.join(self.workdir, name)
        if fresh and os.path.exists(out):
            shutil.rmtree(out)
        cmd = [self.exe] + list(args) + ["-kessler_output_dir", out, "-kessler_progress_interval", "0"]
        if mpi > 1:
            cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-n", str(mpi)] + cmd
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout)
        if expect is not None and p.returncode != expect:
            sys.stdout.write(p.stdout)
            raise AssertionError(f"{name}: exit code {p.returncode}, expected {expect}: {' '.join(cmd)}")
        return out, p.stdout

    def opts(self, scene):
        return ["-options_file", os.path.join(self.runs, scene + ".opts")]


def history(out):
    """history.csv as a dict of numpy arrays."""
    with open(os.path.join(out, "history.csv")) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def summary(out):
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def frames(out):
    """Names of the output groups in time order."""
    import h5py
    with h5py.File(os.path.join(out, "particles.h5"), "r") as f:
        return sorted(f.keys(), key=lambda g: f[g].attrs["time_us"])


def frame(out, group=None):
    """One output group (the last if None) as a dict of numpy arrays plus 'time_us'."""
    import h5py
    with h5py.File(os.path.join(out, "particles.h5"), "r") as f:
        if group is None:
            group = sorted(f.keys(), key=lambda g: f[g].attrs["time_us"])[-1]
        g = f[group]
        d = {k: np.array(g[k]) for k in g.keys()}
        d["time_us"] = float(g.attrs["time_us"])
        return d


def by_id(fr):
    """Sort a frame's arrays by particle id."""
    order = np.argsort(fr["id"])
    return {k: (v[order] if isinstance(v, np.ndarray) and v.shape[:1] == order.shape else v) for k, v in fr.items()}


class Checks:
    """Collects assertions with measured values; prints them; exits non-zero on failure."""

    def __init__(self, name):
        self.name = name
        self.failed = 0

    def check(self, what, ok, measured):
        print(f"[{'PASS' if ok else 'FAIL'}] {self.name}: {what}: {measured}")
        if not ok:
            self.failed += 1

    def done(self):
        if self.failed:
            print(f"{self.name}: {self.failed} check(s) failed")
            sys.exit(1)
        print(f"{self.name}: all checks passed")


def parse_args():
    import argparse
    ap = argparse.ArgumentParser()
    ap.add_argument("--kessler", required=True)
    ap.add_argument("--runs", required=True)
    ap.add_argument("--workdir", required=True)
    a = ap.parse_args()
    return Kessler(a.kessler, a.runs, a.workdir)


def planar_shock(out):
    """The planar impact's shock (runs/planar_impact.opts, output every 0.25 us): shock speed
    (km/s) from the Lagrangian front positions of the last frames, particle velocity, mean
    pressure behind the front (GPa) and its relative rms scatter."""
    fs = frames(out)
    f0 = by_id(frame(out, fs[0]))
    fronts = []
    for g in fs[1:]:
        f = by_id(frame(out, g))
        tg = f["body"] == 1
        z0, vz = f0["position"][tg, 2], f["velocity"][tg, 2]
        up = -np.median(vz[(z0 > -0.08) & (z0 < -0.02)])
        front = z0[vz < -0.5 * up].min()  # Lagrangian position of the shock front
        behind = (z0 < -0.04) & (z0 > front + 0.06)
        p = f["pressure"][tg][behind]
        fronts.append((f["time_us"], front, up, p.mean(), p.std() / p.mean()))
    (t1, z1, _, _, _), (t2, z2, up, P, scatter) = fronts[-3], fronts[-1]
    return 10 * (z1 - z2) / (t2 - t1), up, P, scatter
