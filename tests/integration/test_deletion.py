"""Deleting particles between steps (the rezoner, runs/collision_debris.opts): a fragment leaves
the control volume and is deleted; the colliding blocks must evolve exactly as in the run
without the fragment, under rk 2a and under the FSAL scheme rk 5dp (a stale first-same-as-last
stage after the resize would show as an error far above round-off)."""
import os

import numpy as np

import kessler_testlib as kt

k = kt.parse_args()
c = kt.Checks("deletion")
root = os.path.dirname(k.runs)
for name, ts in (("rk2a", ["-ts_type", "rk", "-ts_rk_type", "2a"]), ("rk5dp", ["-ts_type", "rk", "-ts_rk_type", "5dp"])):
    common = ts + ["-kessler_dt_fixed", "1.5e-4", "-ts_max_time", "0.3"]
    # The options file includes runs/collision.opts by a path relative to the source root.
    ref, _ = k.run(f"{name}_reference", ["-options_file", os.path.join(k.runs, "collision.opts")] + common)
    cwd = os.getcwd()
    os.chdir(root)
    try:
        out, log = k.run(f"{name}_deleted", ["-options_file", os.path.join(k.runs, "collision_debris.opts")] + common)
    finally:
        os.chdir(cwd)
    h, hr = kt.history(out), kt.history(ref)
    fr, f = kt.by_id(kt.frame(ref)), kt.by_id(kt.frame(out))
    n_frag = int(h["particles"][0] - hr["particles"][0])
    c.check(f"{name}: the fragment was deleted", n_frag > 0 and h["particles"][-1] == hr["particles"][-1] and "rezoning" in log,
            f"{int(h['particles'][0])} -> {int(h['particles'][-1])} particles (reference {int(hr['particles'][-1])})")
    same_ids = np.array_equal(fr["id"], f["id"])
    c.check(f"{name}: the same particles remain", same_ids, f"{len(f['id'])} ids")
    if same_ids:
        dx = np.max(np.abs(f["position"] - fr["position"]))
        dv = np.max(np.abs(f["velocity"] - fr["velocity"]))
        c.check(f"{name}: positions as without the fragment (<= 1e-12 cm)", dx <= 1e-12, f"max |dx| = {dx:.2e} cm")
        c.check(f"{name}: velocities as without the fragment (<= 1e-10 km/s)", dv <= 1e-10, f"max |dv| = {dv:.2e} km/s")
    removed = h["removed_J"][-1]
    frag_ke = h["kinetic_J"][0] - hr["kinetic_J"][0]
    c.check(f"{name}: the removed energy is the fragment's", abs(removed - frag_ke) < 1e-9 * frag_ke,
            f"removed {removed:.6e} J, fragment kinetic energy {frag_ke:.6e} J")
    err = abs(h["energy_error_J"][-1]) / hr["kinetic_J"][0]
    c.check(f"{name}: energy balance with the removed energy", err < 1e-3, f"{err:.3e} of the blocks' kinetic energy")
c.done()
