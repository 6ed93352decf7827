"""Half model against full model (runs/oblique_small.opts, an oblique sphere-on-plate impact
with strength elements, symmetric about y = 0): with `-kessler_symmetry y` the history of the
mirrored system - energies, momentum, mass - agrees with the full model within 1 %."""
import numpy as np

import kessler_testlib as kt

k = kt.parse_args()
c = kt.Checks("half model")
full, _ = k.run("full", k.opts("oblique_small"))
half, _ = k.run("half", k.opts("oblique_small") + ["-kessler_symmetry", "y"])
hf, hh = kt.history(full), kt.history(half)
c.check("the half model has about half the particles", abs(hh["particles"][0] / hf["particles"][0] - 0.5) < 0.05,
        f"{int(hh['particles'][0])} of {int(hf['particles'][0])}")
c.check("same mass of the mirrored system", abs(hh["mass_g"][0] / hf["mass_g"][0] - 1) < 1e-12,
        f"{hh['mass_g'][0]:.9g} g vs {hf['mass_g'][0]:.9g} g")
for t in (0.2, 0.3, 0.4, 0.5):
    i, j = np.argmin(np.abs(hf["time_us"] - t)), np.argmin(np.abs(hh["time_us"] - t))
    assert abs(hf["time_us"][i] - t) < 1e-9 and abs(hh["time_us"][j] - t) < 1e-9
    ke0 = hf["kinetic_J"][0]
    for col in ("kinetic_J", "internal_J", "elastic_J", "total_J"):
        diff = abs(hh[col][j] - hf[col][i]) / ke0
        c.check(f"t = {t}: {col} within 1 % (of the initial kinetic energy)", diff < 0.01,
                f"{hh[col][j]:.6g} vs {hf[col][i]:.6g} J")
    p0 = np.hypot(hf["px"][0], hf["pz"][0])
    for col in ("px", "pz"):
        diff = abs(hh[col][j] - hf[col][i]) / p0
        c.check(f"t = {t}: {col} within 1 % of |p0|", diff < 0.01, f"{hh[col][j]:.6g} vs {hf[col][i]:.6g} kg m/s")
    c.check(f"t = {t}: py of the half model is zero", hh["py"][j] == 0, hh["py"][j])
c.check("the impact happened (kinetic energy fell by > 5 %)", hf["kinetic_J"].min() < 0.95 * hf["kinetic_J"][0],
        f"{hf['kinetic_J'].min() / hf['kinetic_J'][0]:.3f}")
c.done()
