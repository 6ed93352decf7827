"""Planar impact, al6061t6 on al6061t6 at 2 km/s (runs/planar_impact.opts; validation.md §1):
behind the shock the mean pressure is 17.95 GPa and the shock moves at 6.64 km/s (both within
5 %). The column is confined by mirror planes, so the motion is 1-D.

With the bonded strength elements (-kessler_element_volume bonded), which tie the particle
Jacobians to the lattice volume, the particle EOS gives the Hugoniot; with the default lattice
volume the lattice sets the particles' volume (checked below, with its step count). The same column without elements
(the contact lattice alone, -flyer_strength false -target_strength false) follows the lattice
Hugoniot instead, Us ~ c + 0.4 up (docs/validation.md, "Known deviations"); the test checks that too, so it
fails if the elements stop carrying the volumetric response.
"""
import numpy as np

import kessler_testlib as kt

k = kt.parse_args()
c = kt.Checks("planar impact")


def shock(name, extra):
    out, _ = k.run(name, k.opts("planar_impact") + ["-kessler_output_interval", "0.25"] + extra)
    Us, up, P, shock.scatter = kt.planar_shock(out)
    shock.summary = kt.summary(out)
    return Us, up, P


def step_record(name, s):
    """The summary's stable-step record: every step set by one mode."""
    modes = ["acoustic", "contact", "breathing", "element"]
    c.check(f"{name}: every step set by one mode", sum(s[f"steps_limited_by_{m}"] for m in modes) == s["steps"],
            ", ".join(f"{m} {s['steps_limited_by_' + m]}" for m in modes) + f" of {s['steps']}")


Us, up, P = shock("planar", ["-kessler_element_volume", "bonded"])
bonded = shock.summary
step_record("bonded", bonded)
c.check("bonded: the element penalty sets the step, far below the acoustic crossing",
        bonded["steps_limited_by_element"] == bonded["steps"] and bonded["dt_over_acoustic_mean"] < 0.05,
        f"dt / dt_acoustic {bonded['dt_over_acoustic_mean']:.4f}")
c.check("particle velocity behind the shock 1.0 km/s (symmetric impact)", abs(up - 1.0) < 0.05, f"{up:.4f} km/s")
c.check("shock speed within 5 % of 6.64 km/s", abs(Us / 6.64 - 1) <= 0.05, f"{Us:.3f} km/s")
c.check("mean pressure behind the shock within 5 % of 17.95 GPa", abs(P / 17.95 - 1) <= 0.05, f"{P:.3f} GPa")
Us_lattice, _, P_lattice = shock("lattice", ["-flyer_strength", "false", "-target_strength", "false",
                                             "-ts_max_time", "0.75"])
c.check("without elements the contact lattice's slower shock (below 6.1 km/s)", Us_lattice < 6.1,
        f"{Us_lattice:.3f} km/s, {P_lattice:.3f} GPa")
# The lattice volume (docs/method.md §2a: the intact lattice sets its particles' volume, a shock
# viscosity on its sub-elements, c3 = 10 for bodies with strength): the same
# Hugoniot state, a smooth column behind the front, at a step near the acoustic crossing.
Us_v, up_v, P_v = shock("lattice_volume", ["-kessler_element_volume", "lattice"])
lattice = shock.summary
c.check("lattice volume: shock speed within 5 % of 6.64 km/s", abs(Us_v / 6.64 - 1) <= 0.05, f"{Us_v:.3f} km/s")
c.check("lattice volume: mean pressure behind the shock within 2 % of 17.95 GPa", abs(P_v / 17.95 - 1) <= 0.02, f"{P_v:.3f} GPa")
c.check("lattice volume: pressure scatter behind the front below 10 %", shock.scatter < 0.10, f"{100 * shock.scatter:.1f} %")
step_record("lattice volume", lattice)
c.check("lattice volume: at least 10x fewer steps than the bonded model", 10 * lattice["steps"] <= bonded["steps"],
        f"{lattice['steps']} against {bonded['steps']}")
c.check("lattice volume: energy error below 1e-3", lattice["max_energy_error_relative"] < 1e-3,
        f"{lattice['max_energy_error_relative']:.2e}")
c.done()
