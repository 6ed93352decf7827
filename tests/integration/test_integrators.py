"""The collision of runs/collision.opts under every explicit integrator users may pick:
euler, rk 2a, 3, 4, 5dp and ssp. Each runs to the end, conserves linear momentum to round-off,
and the higher-order schemes conserve energy to the stated bounds (euler, first order and
unstable on undamped oscillations, only has to finish)."""
import numpy as np

import kessler_testlib as kt

k = kt.parse_args()
c = kt.Checks("integrators")
schemes = {
    # Without the energy-error stop: euler gains 0.3 of the kinetic energy by the end.
    "euler": (["-ts_type", "euler", "-kessler_energy_error_limit", "0"], None),
    "rk2a": (["-ts_type", "rk", "-ts_rk_type", "2a"], 1e-3),
    "rk3": (["-ts_type", "rk", "-ts_rk_type", "3"], 1e-3),
    "rk4": (["-ts_type", "rk", "-ts_rk_type", "4"], 1e-3),
    "rk5dp": (["-ts_type", "rk", "-ts_rk_type", "5dp"], 1e-4),
    "ssp": (["-ts_type", "ssp"], 1e-3),
}
for name, (ts, bound) in schemes.items():
    out, log = k.run(name, k.opts("collision") + ts + ["-ts_max_time", "0.3"])
    h = kt.history(out)
    s = kt.summary(out)
    c.check(f"{name}: reaches the end time", abs(h["time_us"][-1] - 0.3) < 1e-12, f"t = {h['time_us'][-1]}")
    # The type and, for rk, the subtype asked for (ts[1] alone is "rk" for every RK scheme).
    named = s["ts_type"].replace(" ", "")
    if "-ts_rk_type" in ts:
        ok = named == ts[1] + ts[ts.index("-ts_rk_type") + 1]
    else:
        ok = named.startswith(ts[1])
    c.check(f"{name}: summary names the scheme", ok, s["ts_type"])
    pscale = 2 * h["kinetic_J"][0] / 500.0
    dp = max(np.max(np.abs(h[a] - h[a][0])) for a in ("px", "py", "pz"))
    c.check(f"{name}: momentum conserved", dp < 1e-12 * pscale, f"max |dp| = {dp:.2e} kg m/s")
    err = abs(h["energy_error_J"][-1]) / h["kinetic_J"][0]
    if bound is None:
        c.check(f"{name}: energy error is finite", np.isfinite(err), f"{err:.3e}")
    else:
        c.check(f"{name}: energy error < {bound:g} of the initial kinetic energy", err < bound, f"{err:.3e}")
c.done()
