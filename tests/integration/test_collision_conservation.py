"""Two aluminium blocks colliding at 1 km/s in vacuum (runs/collision.opts).

Linear momentum is conserved to round-off, total energy to the integrator's error: below 1e-3
of the initial kinetic energy at the default step, falling with the step at the rate of a
second-order scheme (observed order >= 1.8); total entropy never decreases.
"""
import math

import numpy as np

import kessler_testlib as kt

k = kt.parse_args()
c = kt.Checks("collision")
errors = {}
for cfl in (0.3, 0.15):
    out, log = k.run(f"cfl{cfl}", k.opts("collision") + ["-kessler_cfl", str(cfl), "-kessler_history_interval", "1"])
    h = kt.history(out)
    ke0 = h["kinetic_J"][0]
    err = abs(h["energy_error_J"][-1]) / ke0
    errors[cfl] = err
    c.check(f"cfl {cfl}: the blocks collide (kinetic energy falls by > 5 %)", h["kinetic_J"].min() < 0.95 * ke0,
            f"min KE/KE0 = {h['kinetic_J'].min() / ke0:.4f}")
    p0 = np.array([h["px"][0], h["py"][0], h["pz"][0]])
    mv = kt.summary(out)["initial_kinetic_J"]  # scale: |p| of one block ~ 2 KE / v
    pscale = 2 * ke0 / 500.0  # kg m/s: v = 500 m/s per block
    dp = max(np.max(np.abs(h[a] - h[a][0])) for a in ("px", "py", "pz"))
    c.check(f"cfl {cfl}: linear momentum conserved to round-off", dp < 1e-12 * pscale, f"max |dp| = {dp:.3e} kg m/s of {pscale:.3e}")
    dS = np.diff(h["entropy_J_per_K"])
    c.check(f"cfl {cfl}: total entropy never decreases", dS.min() >= -1e-12 * h["entropy_J_per_K"].max(),
            f"min dS = {dS.min():.3e} J/K, final S = {h['entropy_J_per_K'][-1]:.4e} J/K")
    c.check(f"cfl {cfl}: entropy is produced", h["entropy_J_per_K"][-1] > 0, f"{h['entropy_J_per_K'][-1]:.4e} J/K")

c.check("energy error at the default step < 1e-3 of the initial kinetic energy", errors[0.3] < 1e-3, f"{errors[0.3]:.3e}")
order = math.log2(errors[0.3] / errors[0.15])
c.check("energy error falls at least as fast as second order when the step halves", order >= 1.8,
        f"errors {errors[0.3]:.3e} -> {errors[0.15]:.3e}, observed order {order:.2f}")
c.done()
