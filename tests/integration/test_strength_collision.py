"""The collision of runs/collision.opts with strength elements in both blocks: plastic flow,
failure and erosion put energy into entropy once per step, and the total (kinetic + internal +
contact + elastic) is still conserved, under rk 2a and under rk 5dp (the integrator's error
bound, not the updates, sets each tolerance); momentum to round-off; entropy never falls.
rk 4 at -kessler_cfl 1.5, the fast choice for strength scenes (the bonded elements' stretch
oscillation sets the step, and rk 4 is stable on it to omega dt = 2.8, rk 2a only to about 0.2
with the report's damping), must be stable and conserve energy as well, and land near rk 5dp:
its five times larger steps apply the once-per-step plastic flow less often, which is the
price stated in docs/performance.md (measured +4 % plastic work). Those three run the bonded model
(-kessler_element_volume bonded); the default lattice volume runs under rk 2a and rk 5dp with
the same conservation checks."""
import numpy as np

import kessler_testlib as kt

k = kt.parse_args()
c = kt.Checks("strength collision")
runs = {}
bonded = ["-kessler_element_volume", "bonded"]
for name, ts, bound in (("rk2a", bonded + ["-ts_type", "rk", "-ts_rk_type", "2a"], 1e-3),
                        ("rk5dp", bonded + ["-ts_type", "rk", "-ts_rk_type", "5dp"], 1e-4),
                        ("rk4_cfl1.5", bonded + ["-ts_type", "rk", "-ts_rk_type", "4", "-kessler_cfl", "1.5"], 1e-3),
                        ("lattice_rk2a", ["-kessler_element_volume", "lattice", "-ts_type", "rk", "-ts_rk_type", "2a"], 1e-3),
                        ("lattice_rk5dp", ["-kessler_element_volume", "lattice", "-ts_type", "rk", "-ts_rk_type", "5dp"], 1e-4)):
    out, log = k.run(name, k.opts("collision") + ts + ["-left_strength", "-right_strength", "-ts_max_time", "0.3",
                                                      "-kessler_history_interval", "1"])
    h = kt.history(out)
    ke0 = h["kinetic_J"][0]
    c.check(f"{name}: elements built", h["elements"][0] > 900, f"{int(h['elements'][0])} elements")
    c.check(f"{name}: plastic work done", h["plastic_work_J"][-1] > 1e-3 * ke0, f"{h['plastic_work_J'][-1]:.4e} J")
    c.check(f"{name}: elastic energy stored during the impact", h["elastic_J"].max() > 1e-3 * ke0, f"max {h['elastic_J'].max():.4e} J")
    err = abs(h["energy_error_J"][-1]) / ke0
    c.check(f"{name}: energy error < {bound:g} of the initial kinetic energy", err < bound, f"{err:.3e}")
    dp = max(np.max(np.abs(h[a] - h[a][0])) for a in ("px", "py", "pz"))
    c.check(f"{name}: momentum conserved", dp < 1e-12 * 2 * ke0 / 500.0, f"max |dp| = {dp:.2e} kg m/s")
    dS = np.diff(h["entropy_J_per_K"])
    c.check(f"{name}: entropy never decreases", dS.min() >= -1e-12 * h["entropy_J_per_K"].max(), f"min dS = {dS.min():.2e} J/K")
    runs[name] = h
fast, fine = runs["rk4_cfl1.5"], runs["rk5dp"]
c.check("rk4 at cfl 1.5 takes at least 4x fewer steps than rk 5dp at the default", 4 * fast["step"][-1] <= fine["step"][-1],
        f"{int(fast['step'][-1])} against {int(fine['step'][-1])} steps")
ke0 = fine["kinetic_J"][0]
dke = abs(fast["kinetic_J"][-1] - fine["kinetic_J"][-1]) / ke0
c.check("rk4 at cfl 1.5: final kinetic energy within 1 % of the initial of rk 5dp's", dke < 1e-2, f"{dke:.2e}")
dpl = abs(fast["plastic_work_J"][-1] / fine["plastic_work_J"][-1] - 1)
c.check("rk4 at cfl 1.5: plastic work within 10 % of rk 5dp's", dpl < 0.1, f"{dpl:.3f}")
c.done()
