"""Stability at the extremes: a matrix of short impacts of a sphere (0.24 cm, 3 cells in radius)
onto a plate (0.8 x 0.8 cm, two cells thick or one), half models on the plane of incidence, with
the default model, over impact speed (0.1-50 km/s), obliquity (0-85 degrees), the step factor
(-kessler_cfl 0.1 to 3x the default 0.3), a plate one cell thick, tungsten onto aluminium and
aluminium onto tungsten (density ratio 7), and a gas ball (ideal gas, 0.01 g/cm^3) onto the
aluminium plate. Each runs until the projectile has descended plate thickness + its diameter + the
gap (at most 5 us).

- At -kessler_cfl up to the default every run reaches its end time with exit 0 and an energy
  error at most 1e-3 of the initial kinetic energy.
- Above it a run either does the same or stops with exit 3 and a message naming the time and the
  criterion, and the particle (id and body) when a particle is in trouble (the energy-error limit
  is the whole model's); no run ends in NaN, exits 0 with a larger error, or hangs (each has a
  10 minute limit).
The matrix's outcomes are printed (docs/validation.md, "Stability at the extremes", keeps the table)."""
import math
import os
import re
import subprocess

import kessler_testlib as kt

k = kt.parse_args()
c = kt.Checks("extremes")
a = 0.04  # cell edge of every body


def scene(V, angle=0.0, projectile="al6061t6", plate="al6061t6", plate_cells=2, cfl=None, extra=()):
    d = 6 * a  # the sphere's diameter, whole cells
    t = plate_cells * a  # size n a holds (n + 1/2) a of material (docs/method.md §12, whole-cube bodies)
    gap = 0.9 * a
    th = math.radians(angle)
    # The sphere's lowest point 0.9 a above the plate's top face, on a path that meets the
    # plate near x = 0; the run lasts until it has descended gap + thickness + diameter.
    z = d / 2 + gap
    centre = (-z * math.tan(th), 0.0, z)
    vel = (V * math.sin(th), 0.0, -V * math.cos(th))
    travel = t + d + gap
    t_end = float(f"{min(5.0, 10 * travel / (V * math.cos(th))):.6g}")  # cm over km/s, in us
    args = ["-scene_bodies", "ball,plate",
            "-ball_shape", "sphere", "-ball_diameter", f"{d:.6g}", "-ball_center", ",".join(f"{x:.6g}" for x in centre),
            "-ball_velocity", ",".join(f"{x:.6g}" for x in vel), "-ball_spacing", str(a),
            "-plate_shape", "box", "-plate_size", f"0.8,0.8,{t:.6g}", "-plate_center", f"0.2,0,{-t / 2:.6g}",
            "-plate_material", plate, "-plate_spacing", str(a),
            "-kessler_symmetry", "y", "-kessler_symmetry_origin", "0,0,0",
            "-ts_max_time", f"{t_end:.6g}", "-kessler_output_interval", f"{t_end:.6g}", "-kessler_history_interval", "20"]
    args += ["-ball_material", projectile] + list(extra)
    if cfl is not None:
        args += ["-kessler_cfl", str(cfl)]
    return args, t_end


cases = [(f"speed {V} km/s", dict(V=V)) for V in (0.1, 1.0, 4.0, 10.0, 20.0, 50.0)]
cases += [(f"obliquity {th} deg at 6 km/s", dict(V=6.0, angle=th)) for th in (45, 70, 85)]
cases += [("plate one cell thick at 6 km/s", dict(V=6.0, plate_cells=1)),
          ("plate one cell thick at 20 km/s", dict(V=20.0, plate_cells=1)),
          ("tungsten onto aluminium at 20 km/s", dict(V=20.0, projectile="tungsten")),
          ("aluminium onto tungsten at 10 km/s", dict(V=10.0, plate="tungsten"))]
# Air-like gas at 300 K (0.86 MPa): explicit pair viscosity and conduction against the solid are
# bounded by the gas side's own rate (method.md §6); with the plain mean this run gained energy.
gas = ["-material_gas_gamma", "1.4", "-material_gas_cv", "718", "-material_gas_rho0", "0.01"]
cases += [("gas ball onto aluminium at 2 km/s", dict(V=2.0, projectile="gas", extra=gas))]
cases += [(f"cfl {f} at 10 km/s", dict(V=10.0, cfl=f)) for f in (0.1, 0.2)]
larger = [(f"cfl {f} at 10 km/s", dict(V=10.0, cfl=f)) for f in (0.45, 0.6, 0.9)]
larger += [(f"cfl 0.9 at 50 km/s", dict(V=50.0, cfl=0.9)), ("cfl 0.9, obliquity 85 deg at 6 km/s", dict(V=6.0, angle=85, cfl=0.9))]
larger += [("cfl 0.9, gas ball at 2 km/s", dict(V=2.0, projectile="gas", extra=gas, cfl=0.9))]

outcomes = []
for within, group in ((True, cases), (False, larger)):
    for name, kw in group:
        args, t_end = scene(**kw)
        out = os.path.join(k.workdir, re.sub(r"[^a-z0-9]+", "_", name))
        cmd = [k.exe] + args + ["-kessler_output_dir", out, "-kessler_progress_interval", "0"]
        try:
            p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=600)
        except subprocess.TimeoutExpired:
            c.check(f"{name}: ends within 10 minutes", False, "hung")
            continue
        log = p.stdout
        s = kt.summary(out) if os.path.exists(os.path.join(out, "summary.json")) else {}
        err = s.get("max_energy_error_relative")
        err = float("nan") if err is None else err  # a non-finite error is written as null
        reached = s.get("time_us", 0) >= t_end * (1 - 1e-9)
        finite = math.isfinite(err)
        if p.returncode == 0:
            outcome = f"pass: {s.get('steps')} steps, energy error {err:.1e}"
            ok = reached and finite and err <= 1e-3
        elif p.returncode == 3 and not within:
            stop = [l for l in log.splitlines() if "stopped:" in l]
            message = stop[0] if stop else ""
            # The time and the criterion always; the particle and its body for a particle's trouble
            # (the energy error is the whole model's).
            timed = bool(re.search(r"t = [0-9.e+-]+ us", message))
            named = timed and ("energy error" in message or ("id " in message and "body" in message))
            outcome = f"diagnosed stop: {message.split('stopped: ')[-1][:160]}"
            ok = named
        else:
            outcome = f"exit {p.returncode}: {log.strip().splitlines()[-1] if log.strip() else ''}"
            ok = False
        outcomes.append((name, outcome))
        what = "reaches its end time with exit 0 and energy error <= 1e-3" if within else \
            "passes, or stops with exit 3 naming time, particle, body and criterion"
        c.check(f"{name}: {what}", ok, outcome)
print("\n".join(f"| {n} | {o} |" for n, o in outcomes))
c.done()
