"""Observed temporal order on a smooth problem (runs/acoustic.opts: a small-amplitude standing
wave in a pressurized, mirror-confined block, every contact pressed throughout).

Self-convergence with a fixed step: e(dt) = |u_dt - u_dt/2| over the final velocities and
positions; order = log2(e(dt) / e(dt/2)). rk 2a must show 2 +- 0.3, rk 4 at least 3.5.
"""
import math

import numpy as np

import kessler_testlib as kt

k = kt.parse_args()
c = kt.Checks("integrator order")


def final_state(name, ts, dt):
    out, _ = k.run(name, k.opts("acoustic") + ts + ["-kessler_dt_fixed", repr(dt), "-kessler_history_interval", "1000"])
    f = kt.by_id(kt.frame(out))
    return np.concatenate([f["velocity"].ravel(), f["position"].ravel() * 10.0]), f


def order_of(label, ts, dts):
    states = [final_state(f"{label}_{i}", ts, dt)[0] for i, dt in enumerate(dts)]
    e = [np.max(np.abs(states[i] - states[i + 1])) for i in range(len(states) - 1)]
    orders = [math.log2(e[i] / e[i + 1]) for i in range(len(e) - 1)]
    return e, orders


# The motion is real: the standing wave reaches its expected amplitude.
_, f = final_state("amplitude", [], 1e-4)
c.check("the block vibrates", np.max(np.abs(f["velocity"][:, 2])) > 5e-4, f"max |vz| = {np.max(np.abs(f['velocity'][:, 2])):.3e} km/s")

e2, o2 = order_of("rk2a", ["-ts_type", "rk", "-ts_rk_type", "2a"], [5e-5, 2.5e-5, 1.25e-5])
c.check("rk 2a observed order 2 +- 0.3", abs(o2[-1] - 2) <= 0.3, f"differences {['%.3e' % x for x in e2]}, order {o2[-1]:.3f}")
e4, o4 = order_of("rk4", ["-ts_type", "rk", "-ts_rk_type", "4"], [4e-4, 2e-4, 1e-4])
c.check("rk 4 observed order >= 3.5", o4[-1] >= 3.5, f"differences {['%.3e' % x for x in e4]}, order {o4[-1]:.3f}")
c.done()
