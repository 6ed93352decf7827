#!/usr/bin/python3
"""Strong-scaling benchmark of kessler on MPI (a benchmark, not a test).

A Whipple shield with strength: an al6061t6 sphere at 7 km/s onto an al6061t6 bumper, with a
thicker al6061t6 rear wall behind a standoff, all three bodies with strength elements (kessler's default
for solids). The same scene runs for a fixed number of steps on 1 rank and on N ranks
(mpirun), each with -log_view. For each run the script reports wall time and particle-steps/s
(summary.json: global particle count times steps over the wall time of the run loop), the rate
per rank, the parallel efficiency T1 / (N T_N), the imbalance METIS left (the last
"kessler: balance" line), and the share of the run in each kessler phase from -log_view (the
maximum over ranks; the halo share includes the wait for the slowest rank).

    /usr/bin/python3 bench/strong_scaling.py [build/kessler] [--ranks 2] [--spacing 0.025]
                                              [--steps 200] [--repeat 2] [--markdown FILE]

Run it on an otherwise idle machine: N ranks need N free cores.
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

from benchlib import emit, parse_log_view

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

EVENTS = ["TSStep", "TSFunctionEval", "KesNeighbours", "KesPairForces", "KesElemForces", "KesElemUpdate",
          "KesThermo", "KesHalo", "KesMigrate", "KesPartition", "KesOutput", "KesHistory"]


def scene_options(a, width, thickness, wall_thickness, standoff, diameter, velocity):
    """Whipple shield: sphere just above the bumper's top face z = 0, rear wall `standoff` below."""
    opts = {
        "scene_bodies": "projectile,bumper,wall",
        "projectile_shape": "sphere",
        "projectile_diameter": diameter,
        "projectile_center": f"0,0,{0.5 * diameter + 0.9 * a:.10g}",
        "projectile_velocity": f"0,0,{-velocity:g}",
        "projectile_material": "al6061t6",
        "projectile_spacing": a,
        "bumper_shape": "box",
        "bumper_size": f"{width:.10g},{width:.10g},{thickness:.10g}",
        "bumper_center": f"0,0,{-0.5 * thickness:.10g}",
        "bumper_material": "al6061t6",
        "bumper_spacing": a,
        "wall_shape": "box",
        "wall_size": f"{width:.10g},{width:.10g},{wall_thickness:.10g}",
        "wall_center": f"0,0,{-standoff - 0.5 * wall_thickness:.10g}",
        "wall_material": "al6061t6",
        "wall_spacing": a,
    }
    args = []
    for k, v in opts.items():
        args += [f"-{k}", f"{v:.10g}" if isinstance(v, float) else str(v)]
    return args


def run(kessler, ranks, args, outdir, log):
    cmd = [kessler] + args + ["-kessler_output_dir", outdir]
    if ranks > 1:
        cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-n", str(ranks)] + cmd
    load = os.getloadavg()[0]
    t0 = time.monotonic()
    with open(log, "w") as f:
        p = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT)
    elapsed = time.monotonic() - t0
    text = open(log).read()
    if p.returncode != 0:
        sys.stderr.write(text[-3000:])
        raise SystemExit(f"kessler exited with {p.returncode}: {' '.join(cmd)} (log {log})")
    with open(os.path.join(outdir, "summary.json")) as f:
        summary = json.load(f)
    balance = re.findall(r"imbalance (\S+) % -> (\S+) %, edge cut (\d+)", text)
    return summary, load, elapsed, balance


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("kessler", nargs="?", default=os.path.join(REPO, "build", "kessler"))
    ap.add_argument("--ranks", type=int, default=2, help="the many-rank run (default 2)")
    ap.add_argument("--spacing", type=float, default=0.025, help="BCC spacing, cm (0.025: about 2.6e5 particles)")
    ap.add_argument("--width", type=float, default=2.5, help="bumper and wall width, cm")
    ap.add_argument("--thickness", type=float, default=0.1, help="bumper thickness, cm")
    ap.add_argument("--wall-thickness", type=float, default=0.2,
                    help="rear wall thickness, cm (thicker than the bumper, so that the partition must cut a body)")
    ap.add_argument("--standoff", type=float, default=1.0, help="bumper top to wall top, cm")
    ap.add_argument("--diameter", type=float, default=0.3, help="sphere diameter, cm")
    ap.add_argument("--velocity", type=float, default=7.0, help="sphere speed, km/s")
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=1, help="runs per rank count; the fastest is reported")
    ap.add_argument("--print-command", action="store_true", help="print the kessler command line and exit")
    ap.add_argument("--workdir", help="where outputs go (default: a temporary directory, removed)")
    ap.add_argument("--markdown", help="also write the table to this file")
    opt = ap.parse_args()

    kessler = os.path.abspath(opt.kessler)
    if not os.access(kessler, os.X_OK):
        raise SystemExit(f"no kessler executable at {kessler} (build it, or pass its path)")
    if opt.ranks < 2:
        raise SystemExit(f"--ranks {opt.ranks}: the many-rank run needs at least 2")
    args = scene_options(opt.spacing, opt.width, opt.thickness, opt.wall_thickness, opt.standoff, opt.diameter, opt.velocity) + [
        "-ts_max_time", "1000", "-kessler_max_steps", str(opt.steps),
        "-kessler_history_interval", "100000", "-kessler_progress_interval", "0", "-kessler_output_interval", "0"]
    if opt.print_command:
        print(" ".join([kessler] + args))
        return
    work = opt.workdir or tempfile.mkdtemp(prefix="kessler_scaling_")
    os.makedirs(work, exist_ok=True)
    rows = []
    try:
        for ranks in (1, opt.ranks):
            best = None
            for k in range(opt.repeat):
                name = f"ranks{ranks}_{k}"
                lv = os.path.join(work, name + ".log_view.txt")
                summary, load, elapsed, balance = run(kessler, ranks, args + ["-log_view", ":" + lv],
                                                      os.path.join(work, name), os.path.join(work, name + ".log"))
                print(f"[bench] {ranks} rank(s), run {k + 1}: wall {summary['wall_time_s']:.2f} s, "
                      f"{summary['particle_steps_per_s']:.3g} particle-steps/s, load before {load:.2f}",
                      file=sys.stderr, flush=True)
                if best is None or summary["wall_time_s"] < best[0]["wall_time_s"]:
                    best = (summary, load, balance, parse_log_view(lv, EVENTS))
            summary, load, balance, (total, ev) = best
            rows.append({"ranks": ranks, "summary": summary, "load": load, "balance": balance, "total": total, "ev": ev})
    finally:
        if not opt.workdir:
            shutil.rmtree(work, ignore_errors=True)

    t1 = rows[0]["summary"]["wall_time_s"]
    s0 = rows[0]["summary"]
    lines = [
        f"kessler strong scaling: Whipple shield with strength (al6061t6 sphere {opt.diameter:g} cm at {opt.velocity:g} km/s, "
        f"bumper {opt.width:g} x {opt.width:g} x {opt.thickness:g} cm, wall {opt.wall_thickness:g} cm thick, standoff {opt.standoff:g} cm, spacing {opt.spacing:g} cm), "
        f"{int(s0['particles'])} particles, {int(s0['steps'])} steps, {s0['ts_type']}, on a {os.cpu_count()}-core machine",
        "",
        "| ranks | wall s | particle-steps/s | per rank | efficiency | imbalance | edge cut | halo builds | migrated "
        "| halo share | migration share | partition share | pair forces | element forces | element update | neighbours | thermo | load before |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    pct = lambda r, e: f"{100 * r['ev'][e][1] / r['total']:.1f} %" if e in r["ev"] and r["total"] else "-"
    for r in rows:
        s = r["summary"]
        n = r["ranks"]
        imb = f"{r['balance'][-1][1]} %" if r["balance"] else "-"
        cut = r["balance"][-1][2] if r["balance"] else "-"
        cells = [str(n), f"{s['wall_time_s']:.2f}", f"{s['particle_steps_per_s']:.3g}", f"{s['particle_steps_per_s'] / n:.3g}",
                 f"{100 * t1 / (n * s['wall_time_s']):.0f} %", imb, cut, f"{s['halo_builds']:g}", f"{s['migrated_particles']:g}",
                 pct(r, "KesHalo"), pct(r, "KesMigrate"), pct(r, "KesPartition"), pct(r, "KesPairForces"),
                 pct(r, "KesElemForces"), pct(r, "KesElemUpdate"), pct(r, "KesNeighbours"), pct(r, "KesThermo"), f"{r['load']:.2f}"]
        lines.append("| " + " | ".join(cells) + " |")
    lines += [
        "",
        "wall s, particle-steps/s: summary.json (the run loop, global particles x steps / wall); efficiency: "
        "T1 / (ranks x T); imbalance, edge cut: the last balance line (most loaded rank over the mean work, "
        "neighbouring cells on different ranks); shares: the event's time (maximum over ranks) over the "
        "run's time in -log_view.",
    ]
    emit(lines, opt.markdown)


if __name__ == "__main__":
    main()
