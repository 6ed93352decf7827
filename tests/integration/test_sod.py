"""Sod shock tube (runs/sod.opts; validation.md §2) at the exact solution's t = 0.2 (2 us):
plateau density right of the contact within 10 % of 0.2656 and shock position within 5 % of
0.8504 cm.

Measured (see docs/validation.md, "Known deviations"): the right gas is compressed only ~1.3x and the shock
runs ahead (~2.7 instead of 1.75 in tube units): under strong uniaxial compression the second
neighbours of the BCC lattice come into contact along the tube axis and stiffen it.
"""
import numpy as np

import kessler_testlib as kt

k = kt.parse_args()
c = kt.Checks("sod")
out, _ = k.run("sod", k.opts("sod"))
f0 = kt.by_id(kt.frame(out, kt.frames(out)[0]))
f = kt.by_id(kt.frame(out))
z, z0, right = f["position"][:, 2], f0["position"][:, 2], f["body"] == 1
vz = f["velocity"][:, 2]
moving = right & (vz > 0.5 * 0.927)
shock = z[moving].max()
c.check("shock position within 5 % of 0.8504 cm", abs(shock / 0.8504 - 1) <= 0.05, f"{shock:.4f} cm")
contact = z[~right].max()
plateau = right & (z > contact + 0.02) & (z < shock - 0.02)
rho = f["density"][plateau].mean() if plateau.any() else float("nan")
c.check("plateau density right of the contact within 10 % of 0.2656", abs(rho / 0.2656 - 1) <= 0.10, f"{rho:.4f} g/cm^3")
c.done()
