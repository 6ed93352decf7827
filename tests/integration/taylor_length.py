"""Taylor anvil length (runs/taylor_cu.opts, validation.md §3): the final length of the copper
rod within 5 % of Wilkins & Guinan's at one impact speed: the runs file as it is (10 cells
across the rod, quarter model), to 80 µs, about two minutes. The copper is the runs file's
(Steinberg–Guinan with εᵢ = 0.1, docs/validation.md, "Known deviations"); with the table's εᵢ = 0 the rod
ends 7.7 % short at 153 m/s, which fails the 153 m/s test. At 8 cells across the lengths are
0.745 and 0.654 L0 (5 cells: 0.709 and 0.681), too close to the bound at 153 m/s to test there.
A validation test (CMake option KESSLER_VALIDATION_TESTS, README, "Two commands")."""
import numpy as np

import kessler_testlib as kt

EXPERIMENT = {153: 0.780, 210: 0.643}  # Lf/L0


def check(speed):
    k = kt.parse_args()
    c = kt.Checks(f"Taylor length at {speed} m/s")
    out, _ = k.run(f"taylor{speed}", k.opts("taylor_cu") + [
        "-rod_velocity", f"0,0,-{speed / 1000:.3f}", "-ts_max_time", "80",
        "-kessler_output_interval", "80", "-kessler_history_interval", "50"], timeout=1800)
    h = kt.history(out)
    s = kt.summary(out)
    ke0 = h["kinetic_J"][0]
    ratio = kt.axial_length_ratio(out)
    target = EXPERIMENT[speed]
    c.check(f"final length within 5 % of the experiment's {target} L0", abs(ratio / target - 1) <= 0.05,
            f"L/L0 = {ratio:.4f} ({100 * (ratio / target - 1):+.1f} %)")
    c.check("the rod has stopped (kinetic energy at 80 us < 5 % of the impact energy)", h["kinetic_J"][-1] < 0.05 * ke0,
            f"{h['kinetic_J'][-1] / ke0:.4f}")
    worst = np.max(np.abs(h["energy_error_J"])) / ke0
    c.check("total energy within 0.5 % of the impact energy", worst <= 5e-3, f"max |error| {worst:.2e}")
    c.check("entropy never decreased", s["entropy_decreased"] == 0, str(s["entropy_decreased"]))
    c.done()
