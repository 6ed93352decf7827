"""Energy closure in a Taylor test (runs/taylor_cu.opts at 210 m/s, a coarse rod: 6 cells across):
most of the kinetic energy becomes plastic work, the total energy stays within 0.5 % of the
impact energy over the whole run, and the entropy never decreases (at every history line). The rod must also have
flowed: its intact part (the particles of acting elements) ends at least 15 % shorter, and it
must not spring back."""
import numpy as np

import kessler_testlib as kt

k = kt.parse_args()
c = kt.Checks("Taylor energy closure")
out, _ = k.run("taylor", k.opts("taylor_cu") + ["-rod_velocity", "0,0,-0.210", "-rod_spacing", "0.127",
                                               "-ts_max_time", "80", "-kessler_output_interval", "80",
                                               "-kessler_history_interval", "20"])
h = kt.history(out)
s = kt.summary(out)
ke0 = h["kinetic_J"][0]
worst = np.max(np.abs(h["energy_error_J"])) / ke0
c.check("total energy within 0.5 % of the impact energy at every output", worst <= 5e-3, f"max |error| {worst:.2e}")
c.check("entropy never decreased (at every history line)", s["entropy_decreased"] == 0, str(s["entropy_decreased"]))
c.check("most of the kinetic energy became plastic work", h["plastic_work_J"][-1] > 0.5 * ke0,
        f"plastic work {h['plastic_work_J'][-1] / ke0:.3f} of the impact energy, kinetic left {h['kinetic_J'][-1] / ke0:.3f}")
f0 = kt.frame(out, kt.frames(out)[0])
f = kt.frame(out)
intact0, intact = f0["intact"] > 0, f["intact"] > 0
z0, z = f0["position"][intact0, 2], f["position"][intact, 2]
shortening = 1 - (z.max() - z.min()) / (z0.max() - z0.min())
c.check("the rod is at least 15 % shorter", shortening > 0.15, f"L/L0 = {1 - shortening:.3f}")
# Plastic, not elastic: with the second neighbours of the lattice in contact the rod sprang back
# with 14-19 % of its kinetic energy.
c.check("the rod does not spring back (kinetic energy at the end < 5 % of the impact energy)",
        h["kinetic_J"][-1] < 0.05 * ke0, f"{h['kinetic_J'][-1] / ke0:.4f}")
c.done()
