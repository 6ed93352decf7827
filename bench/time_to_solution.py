#!/usr/bin/python3
"""Time-to-solution benchmark (a benchmark, not a test): what a scene costs to reach a simulated
time, model against model, run back to back on one core.

The scene: an al6061t6 sphere (0.6 cm) at 7 km/s onto an al6061t6 plate (3 x 3 x 0.127 cm),
strength on, BCC spacing 0.0315 cm (about 87,700 particles), the sphere starting 0.9 a above
the plate. Each model runs to the same simulated time (-ts_max_time, default 0.3 us: contact
and the first 0.28 us of penetration), and the script reads summary.json: steps, wall time,
steps per simulated us, mean dt / dt_acoustic, the energy error, and the simulated
particle-us per second of the time loop (particles x simulated us / summary.json's wall_time_s),
the figure a user waits on; the whole process's wall time is given too.

    /usr/bin/python3 bench/time_to_solution.py [build/kessler] [--time 0.3]
        [--models lattice,bonded] [--workdir DIR] [--markdown FILE]

Run on an otherwise idle machine, one process at a time (the load before each run is printed).
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

from benchlib import emit

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SPACING = 0.0315
# "bonded" is the default before the lattice volume (no contact damping, normal or tangential).
MODELS = {
    "lattice": ["-kessler_element_volume", "lattice"],
    "lattice_zeta0": ["-kessler_element_volume", "lattice", "-kessler_contact_damping", "0"],
    "bonded": ["-kessler_element_volume", "bonded", "-kessler_contact_damping", "0", "-kessler_contact_tangential_damping", "0"],
    "bonded_rk4_cfl1.5": ["-kessler_element_volume", "bonded", "-kessler_contact_damping", "0",
                          "-kessler_contact_tangential_damping", "0", "-ts_type", "rk",
                          "-ts_rk_type", "4", "-kessler_cfl", "1.5"],
}


def scene_options(a=SPACING):
    r = round(0.3 / a) * a        # whole cells: a site at the sphere's lowest point
    t = round(0.127 / a) * a
    return ["-scene_bodies", "projectile,plate",
            "-projectile_shape", "sphere", "-projectile_diameter", f"{2 * r:.10g}",
            "-projectile_center", f"0,0,{r + 0.9 * a:.10g}", "-projectile_velocity", "0,0,-7",
            "-projectile_material", "al6061t6", "-projectile_spacing", f"{a:.10g}", "-projectile_strength",
            "-plate_shape", "box", "-plate_size", f"3.0,3.0,{t:.10g}", "-plate_center", f"0,0,{-0.5 * t:.10g}",
            "-plate_material", "al6061t6", "-plate_spacing", f"{a:.10g}", "-plate_strength"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("kessler", nargs="?", default=os.path.join(REPO, "build", "kessler"))
    ap.add_argument("--time", type=float, default=0.3, help="simulated time of each run, us")
    ap.add_argument("--models", default="lattice,bonded", help="comma-separated subset of " + ",".join(MODELS))
    ap.add_argument("--workdir", help="where outputs go (default: a temporary directory, removed)")
    ap.add_argument("--markdown", help="also write the table to this file")
    ap.add_argument("--print-command", action="store_true", help="print the scene's kessler options and exit")
    opt = ap.parse_args()
    if opt.print_command:
        print(" ".join(scene_options()))
        return
    kessler = os.path.abspath(opt.kessler)
    if not os.access(kessler, os.X_OK):
        raise SystemExit(f"no kessler executable at {kessler} (build it, or pass its path)")
    models = [m for m in opt.models.split(",") if m]
    for m in models:
        if m not in MODELS:
            raise SystemExit(f"unknown model {m!r} (known: {', '.join(MODELS)})")
    work = opt.workdir or tempfile.mkdtemp(prefix="kessler_tts_")
    rows = []
    try:
        for m in models:
            out = os.path.join(work, m)
            shutil.rmtree(out, ignore_errors=True)
            cmd = [kessler] + scene_options() + MODELS[m] + [
                "-ts_max_time", f"{opt.time:g}", "-kessler_output_interval", "1000", "-kessler_history_interval", "100000",
                "-kessler_progress_interval", "0", "-kessler_output_dir", out]
            load = os.getloadavg()[0]
            t0 = time.monotonic()
            p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            if p.returncode != 0:
                sys.stderr.write(p.stdout[-3000:])
                raise SystemExit(f"kessler exited with {p.returncode}: {' '.join(cmd)}")
            wall = time.monotonic() - t0
            with open(os.path.join(out, "summary.json")) as f:
                s = json.load(f)
            run = s["wall_time_s"]  # the time loop (the scene's build and the first output excluded)
            rows.append([m, s["particles"], s["steps"], f"{s['steps_per_us']:.0f}", f"{s['dt_over_acoustic_mean']:.3f}",
                         f"{wall:.1f}", f"{run:.1f}", f"{s['particles'] * opt.time / run:.3g}",
                         f"{s['max_energy_error_relative']:.1e}", f"{load:.2f}"])
            print(" | ".join(str(c) for c in rows[-1]), flush=True)
    finally:
        if not opt.workdir:
            shutil.rmtree(work, ignore_errors=True)
    header = ["model", "particles", "steps", "steps/us", "dt/dt_acoustic", "wall s", "time loop s",
              "particle-us per time-loop s", "energy error", "load before"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    emit(lines, opt.markdown)


if __name__ == "__main__":
    main()
