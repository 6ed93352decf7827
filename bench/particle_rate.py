#!/usr/bin/python3
"""Particle-rate benchmark of the kessler hydrodynamic model (a benchmark, not a test).

Runs the kessler executable on a sphere-on-plate scene (al6061t6 sphere onto an al6061t6
plate at 6 km/s, the default rk 2a stepper) at three sizes (about 10k, 50k and 100k
particles), each for a fixed number of steps, and reads wall_time_s and
particle_steps_per_s from the run's summary.json. Each size is then run once more with
-log_view to give the share of the run spent in TSStep and in the RHS (TSFunctionEval).
Prints a markdown table (see bench/README.md for the columns).

    /usr/bin/python3 bench/particle_rate.py [build/kessler] [--sizes 10k,50k] [--steps-scale 0.5]
                                            [--repeat 3] [--no-log-view] [--markdown FILE]

Run it on an otherwise idle machine, one benchmark at a time: the load average before each
run and the process's on-CPU share are printed with the table. One process, no MPI.
"""
import argparse
import json
import math
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time

from benchlib import emit, parse_log_view

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# name -> (BCC spacing a [cm], plate width [cm], steps). Steps scale as 1/particles so each run
# does about the same work (2.5-3e7 particle-steps, 10-15 s at ~2-3e6 particle-steps/s).
SIZES = {
    "10k": (0.030, 0.850, 3000),
    "50k": (0.018, 0.925, 500),
    "100k": (0.0142, 0.890, 250),
}

VELOCITY_KM_S = 6.0
RADIUS_CM = 0.15    # nominal sphere radius; plate thickness = radius
GAP_CELLS = 0.9     # pole-to-plate distance in spacings; contact range is sqrt(3)/2 a = 0.866 a


def scene_options(a, plate_width, strength=True):
    """Sphere-on-plate options, lattices aligned so the projectile starts just touching.

    The sphere diameter and the plate thickness are whole numbers of cells, so a lattice site
    sits at the sphere's lowest point (0, 0, zc - r) and the plate's top face z = 0 carries a
    site layer through (0, 0, 0) (the plate width is not an odd whole number of cells, so its
    lattice origin stays on x = y = 0). That pole pair starts 0.9 a apart, just outside the
    contact distance sqrt(3)/2 a (no overlap at start), and closes within a few steps.
    """
    m = max(2, round(RADIUS_CM / a))
    r = m * a
    cells = plate_width / a
    if abs(cells - round(cells)) < 1e-6 and round(cells) % 2 == 1:
        raise SystemExit(f"plate width {plate_width} is an odd number of cells of {a}: lattices misalign")
    opts = {
        "scene_bodies": "projectile,plate",
        "projectile_shape": "sphere",
        "projectile_diameter": 2 * r,
        "projectile_center": f"0,0,{r + GAP_CELLS * a:.10g}",
        "projectile_velocity": f"0,0,{-VELOCITY_KM_S:g}",
        "projectile_material": "al6061t6",
        "projectile_spacing": a,
        "plate_shape": "box",
        "plate_size": f"{plate_width:.10g},{plate_width:.10g},{r:.10g}",
        "plate_center": f"0,0,{-0.5 * r:.10g}",
        "plate_material": "al6061t6",
        "plate_spacing": a,
        # The full model (kessler's default for solids) builds the 9-node strength elements;
        # --model hydro gives the particle-only model.
        "projectile_strength": "true" if strength else "false",
        "plate_strength": "true" if strength else "false",
    }
    args = []
    for k, v in opts.items():
        args += [f"-{k}", f"{v:.10g}" if isinstance(v, float) else str(v)]
    return args


def run(kessler, args, outdir, log):
    # One process, no mpiexec: the benchmark measures one core. (summary.json's particles and
    # particle_steps_per_s count rank 0's local particles only, so they are not global under MPI.)
    cmd = [kessler] + args + ["-kessler_output_dir", outdir]
    load = os.getloadavg()[0]
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    with open(log, "w") as f:
        p = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT)
    elapsed = time.monotonic() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    if p.returncode != 0:
        sys.stderr.write(open(log).read()[-3000:])
        raise SystemExit(f"kessler exited with {p.returncode}: {' '.join(cmd)} (log {log})")
    with open(os.path.join(outdir, "summary.json")) as f:
        summary = json.load(f)
    # On-CPU share of the process's life: well below 1 means it was descheduled (other load).
    return summary, load, cpu / elapsed if elapsed > 0 else math.nan


def kinetic_converted(outdir):
    """Share of the initial kinetic energy turned into internal and contact energy by the end
    (history.csv is written at step 0 and at the end): > 0 shows the impact is under way."""
    try:
        with open(os.path.join(outdir, "history.csv")) as f:
            lines = [l.strip().split(",") for l in f if l.strip()]
        k = lines[0].index("kinetic_J")
        return 1 - float(lines[-1][k]) / float(lines[1][k])
    except (OSError, ValueError, IndexError, ZeroDivisionError):
        return math.nan


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("kessler", nargs="?", default=os.path.join(REPO, "build", "kessler"),
                    help="kessler executable (default: <repo>/build/kessler)")
    ap.add_argument("--sizes", default=",".join(SIZES), help="comma-separated subset of " + ",".join(SIZES))
    ap.add_argument("--steps-scale", type=float, default=1.0, help="multiply every size's step count")
    ap.add_argument("--repeat", type=int, default=1, help="timed runs per size; the fastest is reported")
    ap.add_argument("--no-log-view", action="store_true", help="skip the -log_view runs")
    ap.add_argument("--print-command", metavar="SIZE",
                    help="print the kessler command line of one size (e.g. for valgrind or perf) and exit")
    ap.add_argument("--model", choices=["strength", "hydro"], default="strength",
                    help="strength: the full model with elements (default); hydro: particles only")
    ap.add_argument("--workdir", help="where outputs go (default: a temporary directory, removed)")
    ap.add_argument("--markdown", help="also write the table to this file")
    opt = ap.parse_args()

    kessler = os.path.abspath(opt.kessler)
    if not os.access(kessler, os.X_OK):
        raise SystemExit(f"no kessler executable at {kessler} (build it, or pass its path)")
    names = [s for s in opt.sizes.split(",") if s]
    for s in names:
        if s not in SIZES:
            raise SystemExit(f"unknown size {s!r} (known: {', '.join(SIZES)})")
    common = ["-ts_max_time", "1000",              # the step count ends the run
              "-kessler_history_interval", "100000",
              "-kessler_progress_interval", "0"]
    if opt.print_command:
        if opt.print_command not in SIZES:
            raise SystemExit(f"unknown size {opt.print_command!r} (known: {', '.join(SIZES)})")
        a, width, steps = SIZES[opt.print_command]
        steps = max(1, round(steps * opt.steps_scale))
        print(" ".join([kessler] + scene_options(a, width, opt.model == "strength") + common + ["-kessler_max_steps", str(steps)]))
        return
    work = opt.workdir or tempfile.mkdtemp(prefix="kessler_bench_")
    os.makedirs(work, exist_ok=True)
    rows = []
    try:
        for name in names:
            a, width, steps = SIZES[name]
            steps = max(1, round(steps * opt.steps_scale))
            args = scene_options(a, width, opt.model == "strength") + common + ["-kessler_max_steps", str(steps)]
            out = os.path.join(work, name)
            print(f"[bench] {name}: spacing {a} cm, {steps} steps ...", file=sys.stderr, flush=True)
            timed = []
            for k in range(opt.repeat):
                summary, load, oncpu = run(kessler, args, out, os.path.join(work, f"{name}.log"))
                timed.append((summary["wall_time_s"], summary, load, oncpu))
                print(f"[bench]   run {k + 1}: wall {summary['wall_time_s']:.2f} s, "
                      f"{summary['particle_steps_per_s']:.3g} particle-steps/s, on-CPU {100 * oncpu:.0f} %, "
                      f"load before {load:.2f}", file=sys.stderr, flush=True)
            timed.sort(key=lambda t: t[0])
            wall, summary, load, oncpu = timed[0]   # the fastest repeat: least disturbed by other load
            row = {"name": name, "spacing": a, "particles": int(summary["particles"]),
                   "steps": int(summary["steps"]), "time_us": summary["time_us"],
                   "wall": wall, "wall_max": timed[-1][0], "rate": summary["particle_steps_per_s"],
                   "load": max(t[2] for t in timed), "oncpu": oncpu,
                   "converted": kinetic_converted(out)}
            if not opt.no_log_view:
                lv = os.path.join(work, f"{name}.log_view.txt")
                out_lv = os.path.join(work, name + "_log_view")
                _, row["load_lv"], _ = run(kessler, args + ["-log_view", ":" + lv], out_lv,
                                           os.path.join(work, f"{name}_log_view.log"))
                total, ev = parse_log_view(lv, ("TSStep", "TSFunctionEval"))
                if total and "TSStep" in ev:
                    row["ts_share"] = ev["TSStep"][1] / total
                    row["ts_rate"] = row["particles"] * ev["TSStep"][0] / ev["TSStep"][1]
                if total and "TSFunctionEval" in ev:
                    row["rhs_share"] = ev["TSFunctionEval"][1] / total
            rows.append(row)
    finally:
        if not opt.workdir:
            shutil.rmtree(work, ignore_errors=True)

    def opt_fmt(r, k, f):
        return f(r[k]) if k in r else "-"

    pct = lambda v: f"{100 * v:.1f} %"
    lines = [
        f"kessler particle-rate benchmark: al6061t6 sphere onto al6061t6 plate at {VELOCITY_KM_S:g} km/s, "
        f"rk 2a, {'strength elements (the full model)' if opt.model == 'strength' else 'particles only (hydrodynamic)'}, "
        f"one process on a {os.cpu_count()}-core machine",
        "",
        "| size | spacing cm | particles | steps | simulated us | wall s | particle-steps/s | per core "
        "| on-CPU | TSStep share | RHS share | TSStep particle-steps/s | KE converted | load before |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        load = f"{r['load']:.2f}" + (f" / {r['load_lv']:.2f}" if "load_lv" in r else "")
        cells = [r["name"], f"{r['spacing']:g}", str(r["particles"]), str(r["steps"]), f"{r['time_us']:.4g}",
                 f"{r['wall']:.2f}" + (f" (max {r['wall_max']:.2f})" if opt.repeat > 1 else ""), f"{r['rate']:.3g}",
                 f"{r['rate']:.3g}",
                 f"{100 * r['oncpu']:.0f} %", opt_fmt(r, "ts_share", pct), opt_fmt(r, "rhs_share", pct),
                 opt_fmt(r, "ts_rate", lambda v: f"{v:.3g}"), f"{100 * r['converted']:.2g} %", load]
        lines.append("| " + " | ".join(cells) + " |")
    lines += [
        "",
        "wall s and particle-steps/s: summary.json of the fastest of --repeat timed runs (wall_time_s "
        "covers the whole run loop, including the start and end particle frames); TSStep/RHS shares and TSStep particle-steps/s: the separate "
        "-log_view run (RHS = TSFunctionEval, inside TSStep); on-CPU: CPU time / elapsed time of the "
        "fastest timed process (below ~95 %: it was descheduled by other load); KE converted: share of the "
        "initial kinetic energy turned into internal and contact energy by the end; load: highest 1-minute load average seen "
        "before the timed runs / before the -log_view run (the benchmark itself adds about 1).",
    ]
    emit(lines, opt.markdown)


if __name__ == "__main__":
    main()
