#!/usr/bin/python3
"""Speed against accuracy: run option sets on reference problems, write a CSV and a PNG.

  /usr/bin/python3 tools/speed_accuracy.py [--exe build/kessler] [--out speed_accuracy]
         [--set NAME="OPTIONS" ...] [--only NAME,...] [--problems planar,collision,default]

The sets: "old default" is the bonded volumetric penalty without contact damping, normal or
tangential (the default before the lattice volume); "lattice" the default (lattice volume, docs/method.md §2a, with the
contact damping of §6), "lattice zeta=0" without the damping (the contact step then 1/(2 omega)),
"zeta=0.05" with more; "rk4", "rk3" other PETSc RK schemes at larger -kessler_cfl. Each option set runs on each problem (one kessler process at a time); the CSV has one row per
(set, problem): steps, wall time, steps per simulated us, the mean dt / dt_acoustic, the error
and the exit code. The PNG has one panel per problem, error against wall time, a point per set,
the Pareto front (no other set both faster and more accurate) joined and its points filled.

Errors (each against data independent of the option sets):
  planar     planar impact al6061t6 at 2 km/s (runs/planar_impact.opts): the larger of the
             relative errors of the shock speed (6.64 km/s) and the pressure behind it (17.95 GPa)
  waves      longitudinal standing wave with elements (runs/acoustic.opts at 600 K): relative
             error of the wave speed against sqrt((K + 4 mu/3)/rho) = 6.41 km/s
  taylor     Taylor anvil, copper at 210 m/s, coarse (5 cells across the rod, runs/taylor_cu.opts):
             relative error of the final length against the experiment's 0.643 L0
  collision  two blocks with strength at 1 km/s (runs/collision.opts): largest energy error of
             the run over the initial kinetic energy
  default    the default scene to 0.5 us (runs/default.opts): the same energy error
"""
import argparse
import csv
import os
import shutil
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "tests", "integration"))
import kessler_testlib as kt  # noqa: E402

LATTICE = "-kessler_element_volume lattice"  # the default, named so that the sets read alike
OLD = "-kessler_element_volume bonded -kessler_contact_damping 0 -kessler_contact_tangential_damping 0"
SETS = {
    "old default": OLD,
    "old default rk4 cfl1.5": OLD + " -ts_rk_type 4 -kessler_cfl 1.5",
    "lattice zeta=0": LATTICE + " -kessler_contact_damping 0",
    "lattice": LATTICE,
    "lattice zeta=0.05": LATTICE + " -kessler_contact_damping 0.05",
    "lattice cfl0.45": LATTICE + " -kessler_cfl 0.45",
    "lattice rk3 cfl0.6": LATTICE + " -ts_rk_type 3 -kessler_cfl 0.6",
    "lattice rk4 cfl1": LATTICE + " -ts_rk_type 4 -kessler_cfl 1.0",
}


def planar_error(out):
    """Shock speed and pressure behind the front, as tests/integration/test_planar_impact.py."""
    Us, _, P, _ = kt.planar_shock(out)
    return max(abs(Us / 6.64 - 1), abs(P / 17.95 - 1)), f"Us {Us:.3f} km/s, P {P:.2f} GPa"


def wave_error(out):
    rho0, c0, G0 = 2.703, 5.240, 27.6  # al6061t6 (materials.csv): g/cm^3, km/s, GPa
    expected = ((rho0 * c0 ** 2 + 4 * G0 / 3) / rho0) ** 0.5
    c, _ = kt.standing_wave_speed(out, 0.4)
    return abs(c / expected - 1), f"c_l {c:.3f} km/s"


def taylor_error(out):
    ratio = kt.axial_length_ratio(out)
    return abs(ratio / 0.643 - 1), f"L/L0 {ratio:.4f}"


def energy_error(out):
    s = kt.summary(out)
    return s["max_energy_error_relative"], f"energy error {s['max_energy_error_relative']:.2e}"


PROBLEMS = {
    "planar": (["-options_file", "planar_impact.opts", "-kessler_output_interval", "0.25"], planar_error),
    "waves": (["-options_file", "acoustic.opts", "-block_temperature", "600", "-block_velocity_sine", "1e-3,2,1",
               "-ts_max_time", "1.5", "-kessler_history_interval", "5", "-block_strength"], wave_error),
    "taylor": (["-options_file", "taylor_cu.opts", "-rod_velocity", "0,0,-0.210", "-rod_spacing", "0.1524",
                "-ts_max_time", "80", "-kessler_output_interval", "80", "-kessler_history_interval", "50"], taylor_error),
    "collision": (["-options_file", "collision.opts", "-left_strength", "-right_strength"], energy_error),
    "default": (["-options_file", "default.opts", "-ts_max_time", "0.5", "-kessler_output_interval", "0"], energy_error),
}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--exe", default=os.path.join(ROOT, "build", "kessler"))
    ap.add_argument("--out", default="speed_accuracy")
    ap.add_argument("--set", action="append", default=[], help='NAME="OPTIONS": an option set of your own')
    ap.add_argument("--only", help="comma-separated names of the sets to run")
    ap.add_argument("--problems", default=",".join(PROBLEMS))
    args = ap.parse_args()
    sets = dict(SETS)
    for s in args.set:
        if "=" not in s:
            sys.exit(f"speed_accuracy: --set {s!r}: expected NAME=\"OPTIONS\"")
        name, opts = s.split("=", 1)
        sets[name] = opts
    if args.only:
        names = args.only.split(",")
        unknown = [n for n in names if n not in sets]
        if unknown:
            sys.exit(f"speed_accuracy: --only: unknown set(s) {', '.join(unknown)}; known: {', '.join(sets)}")
        sets = {n: sets[n] for n in names}
    problems = args.problems.split(",")
    unknown = [p for p in problems if p not in PROBLEMS]
    if unknown:
        sys.exit(f"speed_accuracy: --problems: unknown {', '.join(unknown)}; known: {', '.join(PROBLEMS)}")
    if not os.path.exists(args.exe):
        sys.exit(f"speed_accuracy: no kessler executable at {args.exe} (build it, or give --exe)")
    os.makedirs(args.out, exist_ok=True)
    rows = []
    for problem in problems:
        base, measure = PROBLEMS[problem]
        base = [os.path.join(ROOT, "runs", a) if a.endswith(".opts") else a for a in base]
        for name, opts in sets.items():
            out = os.path.join(args.out, "runs", f"{problem}_{name.replace(' ', '_')}")
            shutil.rmtree(out, ignore_errors=True)
            cmd = [args.exe] + base + opts.split() + ["-kessler_output_dir", out, "-kessler_progress_interval", "0"]
            p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            s = kt.summary(out) if os.path.exists(os.path.join(out, "summary.json")) else None
            if p.returncode != 0 or s is None:
                error, note = float("nan"), f"exit {p.returncode}"
            else:
                error, note = measure(out)
            row = {"set": name, "problem": problem, "options": opts, "exit": p.returncode,
                   "steps": s["steps"] if s else 0, "wall_s": s["wall_time_s"] if s else float("nan"),
                   "steps_per_us": s["steps_per_us"] if s else float("nan"),
                   "dt_over_acoustic": s["dt_over_acoustic_mean"] if s else float("nan"),
                   "error": error, "note": note}
            rows.append(row)
            print(f"{problem:10s} {name:20s} steps {row['steps']:7.0f}  wall {row['wall_s']:8.1f} s  "
                  f"dt/dt_ac {row['dt_over_acoustic']:.3f}  error {error:.3g}  ({note})", flush=True)
    with open(os.path.join(args.out, "speed_accuracy.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    plot(rows, problems, os.path.join(args.out, "speed_accuracy.png"))
    print(f"wrote {args.out}/speed_accuracy.csv and {args.out}/speed_accuracy.png")


def pareto(points):
    """Indices of the points no other point beats in both wall time and error."""
    front = []
    for i, (t, e) in enumerate(points):
        if not np.isfinite(e):
            continue
        if not any((t2 <= t and e2 <= e) and (t2 < t or e2 < e) for j, (t2, e2) in enumerate(points) if j != i and np.isfinite(e2)):
            front.append(i)
    return sorted(front, key=lambda i: points[i][0])


def plot(rows, problems, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(problems), figsize=(5 * len(problems), 4.2), squeeze=False)
    for ax, problem in zip(axes[0], problems):
        mine = [r for r in rows if r["problem"] == problem]
        pts = [(r["wall_s"], max(r["error"], 1e-9)) for r in mine]
        front = pareto(pts)
        for i, r in enumerate(mine):
            t, e = pts[i]
            if not np.isfinite(r["error"]):
                continue
            ax.plot(t, e, "o", mfc="C0" if i in front else "none", mec="C0")
            ax.annotate(r["set"], (t, e), fontsize=7, xytext=(3, 3), textcoords="offset points")
        if front:
            ax.plot([pts[i][0] for i in front], [pts[i][1] for i in front], "-", color="C0", alpha=0.5)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time (s, one core)")
        ax.set_ylabel("error")
        ax.set_title(problem)
        ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
