"""Numerical trouble stops the run with a diagnostic naming the particle, its body, the
criterion and the time (for the energy error, which is global: the step and the scheme), exit
code 3; the outputs up to the stop stay readable."""
import os
import re

import kessler_testlib as kt

k = kt.parse_args()
c = kt.Checks("numerical trouble")
cases = {
    # A step 60x the stable one: the contacts overshoot and a particle is crushed (the
    # energy-error stop, which would come first, off).
    "blow_up": (["-kessler_dt_fixed", "0.01", "-kessler_energy_error_limit", "0"], r"numerical trouble at t = [0-9.e-]+ us \(step \d+\): .+ at particle id \d+ \(body '(left|right)'\)"),
    # A floor on the step above the stable step: dt collapse.
    "dt_collapse": (["-kessler_dt_min", "1"], r"dt collapse at t = [0-9.e-]+ us \(step \d+\): stable step .* below -kessler_dt_min .* limited by particle id \d+ \(body '(left|right)'\)"),
    # The blow-up's step with the energy-error stop on: it comes first, naming the fixed step.
    "energy_growth_fixed_step": (["-kessler_dt_fixed", "0.01"],
                                 r"energy error at t = [0-9.e-]+ us \(step \d+\): [0-9.e-]+ of the initial kinetic energy, beyond -kessler_energy_error_limit 0.001; the step \(-kessler_dt_fixed 0.01 us\) is unstable for rk 2a"),
    # rk 2a at five times its step on bonded elements: the stretch oscillation grows and the
    # energy error passes the limit (1e-3 of the initial kinetic energy) before anything else.
    "energy_growth": (["-left_strength", "-right_strength", "-kessler_element_volume", "bonded", "-kessler_cfl", "1.5"],
                      r"energy error at t = [0-9.e-]+ us \(step \d+\): [0-9.e-]+ of the initial kinetic energy, beyond -kessler_energy_error_limit 0.001; the step \(dt [0-9.e-]+ us, -kessler_cfl 1.5\) is unstable for rk 2a"),
    # The energy error is checked at the end of the run too, not only at history lines: one
    # huge step ends the run at step 1, before the first checked line (exit 0 before); and a
    # run whose history lines are farther apart than the run is long.
    "energy_error_at_end_fixed_step": (["-kessler_dt_fixed", "10"],
                                       r"energy error at t = [0-9.e-]+ us \(step 1\): [0-9.e+-]+ of the initial kinetic energy, beyond -kessler_energy_error_limit 0.001; the step \(-kessler_dt_fixed 10 us\) is unstable for rk 2a"),
    "energy_error_at_end_sparse_history": (["-kessler_cfl", "2", "-kessler_history_interval", "100000"],
                                           r"energy error at t = [0-9.e-]+ us \(step \d+\): [0-9.e+-]+ of the initial kinetic energy, beyond -kessler_energy_error_limit 0.001; the step \(dt [0-9.e-]+ us, -kessler_cfl 2\) is unstable for rk 2a"),
}
for name, (args, pattern) in cases.items():
    out, log = k.run(name, k.opts("collision") + args, expect=None)
    import subprocess
    code = subprocess.run([k.exe] + k.opts("collision") + args + ["-kessler_output_dir", out + "_again", "-kessler_progress_interval", "0"],
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    c.check(f"{name}: exit code 3", code.returncode == 3, code.returncode)
    c.check(f"{name}: diagnostic on stderr names particle, body, criterion and time", re.search(pattern, code.stderr) is not None,
            code.stderr.strip().splitlines()[-1] if code.stderr.strip() else "(nothing on stderr)")
    h = kt.history(out)
    c.check(f"{name}: history.csv and the last frame are readable", len(h["time_us"]) >= 1 and os.path.exists(os.path.join(out, "particles.xmf")),
            f"{len(h['time_us'])} history lines, last frame at t = {kt.frame(out)['time_us']}")
    c.check(f"{name}: summary.json records the stop", kt.summary(out)["exit_status"] == 3, kt.summary(out)["exit_status"])
    if name.startswith("energy"):
        c.check(f"{name}: summary.json says the energy-error limit was passed", kt.summary(out)["energy_error_limit_exceeded"] == 1,
                kt.summary(out)["energy_error_limit_exceeded"])
c.done()
