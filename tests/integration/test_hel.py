"""Elastic precursor (runs/hel.opts): al6061t6 onto al6061t6 at 0.3 km/s, above the Hugoniot
elastic limit. The elastic wave runs ahead of the plastic wave; the longitudinal stress of the
plateau between them, sigma_zz = P + 2/3 sigma_eq (uniaxial strain), is within 10 % of
HEL = Y (K + 4 mu/3) / (2 mu), Y the report's yield stress Y0 / J of al6061t6 at the
plateau's density (the temperature factor is 1 to 1e-4 there)."""
import numpy as np

import kessler_testlib as kt

k = kt.parse_args()
c = kt.Checks("elastic precursor")
rho0, c0, G0, Y0 = 2.703, 5.240, 27.6, 0.29  # g/cm^3, km/s, GPa, GPa (materials.csv)
K = rho0 * c0 ** 2
a = 0.02  # cm, lattice spacing of runs/hel.opts

out, _ = k.run("hel", k.opts("hel"))
f0 = kt.by_id(kt.frame(out, kt.frames(out)[0]))
f = kt.by_id(kt.frame(out))
target = f["body"] == 1
z0 = np.round(f0["position"][target, 2], 6)
layers = np.unique(z0)[::-1]  # from the impact face down
mean = lambda field: np.array([field[target][z0 == z].mean() for z in layers])
v = mean(-f["velocity"][:, 2])
szz = mean(f["pressure"] + 2.0 / 3.0 * f["equivalent_stress"])
rho = mean(f["density"])
v_final = np.max(v)
plastic_front = layers[np.nonzero(v > 0.5 * v_final)[0].max()]
elastic_front = layers[np.nonzero(v > 0.02 * v_final)[0].max()]
length = plastic_front - elastic_front
c.check("the precursor has separated from the plastic wave (>= 5 cells)", length >= 5 * a,
        f"elastic front z0 = {elastic_front:.3f} cm, plastic front {plastic_front:.3f} cm")
plateau = (layers < plastic_front - 0.25 * length) & (layers > elastic_front + 0.25 * length)
sigma = szz[plateau].mean()
Y = Y0 * rho[plateau].mean() / rho0
hel = Y * (K + 4 * G0 / 3) / (2 * G0)
c.check("precursor amplitude within 10 % of the HEL", abs(sigma / hel - 1) <= 0.10,
        f"sigma_zz = {sigma:.4f} GPa vs HEL {hel:.4f} GPa (Y = {Y:.4f} GPa), particle velocity {v[plateau].mean():.4f} km/s")
c.check("behind the plastic wave the stress is well above the HEL", szz.max() > 3 * hel, f"{szz.max():.3f} GPa")
c.done()
