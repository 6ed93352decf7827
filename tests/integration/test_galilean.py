"""Galilean invariance of the whole program: runs/collision.opts, and the same scene with a
uniform velocity added to every body, give the same relative motion, internal energy and
entropy (<= 1e-9 relative)."""
import numpy as np

import kessler_testlib as kt

k = kt.parse_args()
c = kt.Checks("galilean")
V = np.array([3.0, -2.0, 1.5])  # km/s
# A fixed step: the stable-step rule is frame-invariant too, but its round-off would change
# the step sequence. The impact is chaotic at the particle scale: round-off differences of the
# two frames grow about tenfold every 0.05 us once the blocks touch (1e-10 at 0.15 us, 1e-6 at
# 0.4 us), so the comparison is made 0.1 us into the impact.
common = ["-ts_max_time", "0.15", "-kessler_history_interval", "50", "-kessler_dt_fixed", "1.5e-4"]
ref, _ = k.run("rest_frame", k.opts("collision") + common)
moved, _ = k.run("moving_frame", k.opts("collision") + common + [
    "-left_velocity", ",".join(str(x) for x in V + [0.5, 0, 0]),
    "-right_velocity", ",".join(str(x) for x in V + [-0.5, 0, 0])])
h0, h1 = kt.history(ref), kt.history(moved)
f0, f1 = kt.by_id(kt.frame(ref)), kt.by_id(kt.frame(moved))
t = f0["time_us"]
c.check("the blocks are in contact", h0["contact_J"][-1] > 1e-3 * h0["kinetic_J"][0] and h0["internal_J"][-1] > 1e-3 * h0["kinetic_J"][0],
        f"contact {h0['contact_J'][-1]:.3e} J, internal {h0['internal_J'][-1]:.3e} J")
c.check("same end time", f1["time_us"] == t, f"{t} vs {f1['time_us']}")
rel = lambda a, b: abs(a - b) / abs(b)
c.check("internal energy (<= 1e-9 relative)", rel(h1["internal_J"][-1], h0["internal_J"][-1]) <= 1e-9,
        f"{h0['internal_J'][-1]:.12e} vs {h1['internal_J'][-1]:.12e}")
c.check("entropy (<= 1e-9 relative)", rel(h1["entropy_J_per_K"][-1], h0["entropy_J_per_K"][-1]) <= 1e-9,
        f"{h0['entropy_J_per_K'][-1]:.12e} vs {h1['entropy_J_per_K'][-1]:.12e}")
c.check("contact energy (<= 1e-9 of the internal energy)", abs(h1["contact_J"][-1] - h0["contact_J"][-1]) <= 1e-9 * h0["internal_J"][-1],
        f"{h0['contact_J'][-1]:.6e} vs {h1['contact_J'][-1]:.6e}")
shift = V * 0.1 * t  # km/s -> cm/us
size = 0.24
dx = np.max(np.abs((f1["position"] - shift) - f0["position"]))
c.check("relative motion (positions less V t, <= 1e-9 of the body size)", dx <= 1e-9 * size, f"max |dx| = {dx:.3e} cm")
dv = np.max(np.abs((f1["velocity"] - V) - f0["velocity"]))
c.check("velocities less V (<= 1e-9 km/s)", dv <= 1e-9, f"max |dv| = {dv:.3e} km/s")
c.done()
