"""Planar impact, al6061t6 on al6061t6 at 2 km/s (runs/planar_impact.opts; validation.md §1):
behind the shock the mean pressure is 17.95 GPa and the shock moves at 6.64 km/s (both within
5 %). The column is confined by mirror planes, so the motion is 1-D.

The bodies have their (default) bonded strength elements, which tie the particle Jacobians to
the lattice volume: the particle EOS then gives the Hugoniot. The same column without elements
(the contact lattice alone, -flyer_strength false -target_strength false) follows the lattice
Hugoniot instead, Us ~ c + 0.4 up (README, "Known deviations"); the test checks that too, so it
fails if the elements stop carrying the volumetric response.
"""
import numpy as np

import kessler_testlib as kt

k = kt.parse_args()
c = kt.Checks("planar impact")


def shock(name, extra):
    out, _ = k.run(name, k.opts("planar_impact") + ["-kessler_output_interval", "0.25"] + extra)
    fs = kt.frames(out)
    f0 = kt.by_id(kt.frame(out, fs[0]))
    fronts = []
    for g in fs[1:]:
        f = kt.by_id(kt.frame(out, g))
        tg = f["body"] == 1
        z0, vz = f0["position"][tg, 2], f["velocity"][tg, 2]
        up = -np.median(vz[(z0 > -0.08) & (z0 < -0.02)])
        front = z0[vz < -0.5 * up].min()  # Lagrangian position of the shock front
        behind = (z0 < -0.04) & (z0 > front + 0.06)
        fronts.append((f["time_us"], front, up, f["pressure"][tg][behind].mean()))
    (t1, z1, _, _), (t2, z2, up, P) = fronts[-3], fronts[-1]
    return 10 * (z1 - z2) / (t2 - t1), up, P


Us, up, P = shock("planar", [])
c.check("particle velocity behind the shock 1.0 km/s (symmetric impact)", abs(up - 1.0) < 0.05, f"{up:.4f} km/s")
c.check("shock speed within 5 % of 6.64 km/s", abs(Us / 6.64 - 1) <= 0.05, f"{Us:.3f} km/s")
c.check("mean pressure behind the shock within 5 % of 17.95 GPa", abs(P / 17.95 - 1) <= 0.05, f"{P:.3f} GPa")
Us_lattice, _, P_lattice = shock("lattice", ["-flyer_strength", "false", "-target_strength", "false",
                                             "-ts_max_time", "0.75"])
c.check("without elements the contact lattice's slower shock (below 6.1 km/s)", Us_lattice < 6.1,
        f"{Us_lattice:.3f} km/s, {P_lattice:.3f} GPa")
c.done()
