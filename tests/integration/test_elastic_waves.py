"""Elastic longitudinal waves (runs/acoustic.opts at 600 K: a standing wave in a block confined
by mirror planes on all six sides, i.e. uniaxial strain). The kinetic energy of the mode
K(t) ~ cos^2(omega t) has its minima L/c apart: without elements c is the composite bulk wave
speed sqrt(K/rho), with strength elements the longitudinal speed sqrt((K + 4 mu/3)/rho);
both within 5 % of the material's (al6061t6: K = rho0 c0^2, mu = G0)."""
import math

import numpy as np

import kessler_testlib as kt

k = kt.parse_args()
c = kt.Checks("elastic waves")
rho0, c0, G0 = 2.703, 5.240, 27.6  # g/cm^3, km/s, GPa (materials.csv)
K = rho0 * c0 ** 2                  # GPa
L = 0.4                             # cm, the block's length along the wave


def wave_speed(out):
    return kt.standing_wave_speed(out, L)


common = k.opts("acoustic") + ["-block_temperature", "600", "-block_velocity_sine", "1e-3,2,1", "-ts_max_time", "1.5",
                               "-kessler_history_interval", "5"]
out, _ = k.run("bulk", common)
cb, tb = wave_speed(out)
expected = math.sqrt(K / rho0)
c.check("bulk wave speed without elements within 5 % of sqrt(K/rho)", abs(cb / expected - 1) <= 0.05,
        f"{cb:.3f} km/s vs {expected:.3f} (minima at {np.round(tb, 3)} us)")
out, _ = k.run("longitudinal", common + ["-block_strength"])
h = kt.history(out)
# (The elements also hold the static thermal pressure of the 600 K block: count the swing.)
swing = h["elastic_J"].max() - h["elastic_J"].min()
c.check("elements carry the wave", swing > 0.1 * h["kinetic_J"].max(),
        f"elastic energy swing {swing:.3e} J, max kinetic {h['kinetic_J'].max():.3e} J")
cl, tl = wave_speed(out)
expected = math.sqrt((K + 4 * G0 / 3) / rho0)
c.check("longitudinal wave speed with elements within 5 % of sqrt((K + 4 mu/3)/rho)", abs(cl / expected - 1) <= 0.05,
        f"{cl:.3f} km/s vs {expected:.3f} (minima at {np.round(tl, 3)} us)")
c.check("no plastic flow at this amplitude", h["plastic_work_J"][-1] == 0, f"{h['plastic_work_J'][-1]:.3e} J")
c.done()
