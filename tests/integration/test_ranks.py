"""The same answer on any number of ranks (mpirun).

- Ranks agree: the half model (symmetry plane y = 0) of an oblique 7 km/s impact with strength,
  1000 steps, in which elements fail by spall and shear, erode and leave pairs in grace, on 1, 2
  and 3 ranks: the same particle count, failures, erosions and pairs in grace at every history
  line; total mass to round-off; total energy and momentum within 1e-10 relative; final
  positions (matched by id) within 1e-9 of the body size.
- The same oblique impact with the lattice volume on 1 and 2 ranks, and its collision shuffled
  on 2 ranks: the same checks.
- Rebalancing mid-run (METIS every 100 steps) changes nothing but the timing: the same checks.
- Migration under stress: two strength blocks colliding at 10 km/s, their cells dealt to the
  ranks at random every 5 steps (-kessler_partition shuffle), so that every particle changes
  rank every few steps, on 2 and 3 ranks: no particle and no element lost (the count of intact
  elements follows the one-rank run line by line), and the same checks.
- Restart: a 2-rank run with checkpoints, restarted on 2 ranks, goes on bit for bit (history.csv
  and final state identical); restarted on 3 ranks and on 1, it ends within the tolerances above.
  A 2-rank run killed with SIGKILL restarts from the latest complete checkpoint, ignoring a torn
  one with a message, and ends where the uninterrupted run ends.
"""
import filecmp
import glob
import os
import shutil
import signal
import subprocess
import time

import numpy as np

import kessler_testlib as kt

k = kt.parse_args()
c = kt.Checks("ranks")

oblique = k.opts("oblique_small") + ["-kessler_symmetry", "y", "-ball_center", "0,0,0.147", "-ball_velocity", "7,0,-7",
                                     "-ts_max_time", "10", "-ts_max_steps", "1000", "-kessler_output_interval", "0"]
oblique_size = 0.72  # cm, the plate
collision = k.opts("collision") + ["-left_strength", "-right_strength", "-left_velocity", "5,0,0",
                                   "-right_velocity", "-5,0,0", "-ts_max_time", "10", "-ts_max_steps", "800",
                                   "-kessler_history_interval", "20"]
collision_size = 0.24  # cm, a block


def agree(name, ref, out, size):
    """The checks of ranks agreeing: out against the one-rank run ref."""
    ha, hb = kt.history(ref), kt.history(out)
    c.check(f"{name}: the same history lines", len(ha["step"]) == len(hb["step"]) and np.array_equal(ha["step"], hb["step"]),
            f"{len(hb['step'])} lines")
    if len(ha["step"]) != len(hb["step"]):
        return
    for key in ["particles", "elements", "eroded", "grace_pairs"] + [s for s in ha if s.startswith("failed_")]:
        c.check(f"{name}: {key} the same at every history line", np.array_equal(ha[key], hb[key]),
                f"final {hb[key][-1]:g} (one rank {ha[key][-1]:g})")
    # A sum in another order differs in its last bits.
    dm = np.max(np.abs(hb["mass_g"] - ha["mass_g"]) / ha["mass_g"])
    c.check(f"{name}: total mass to round-off (1e-14)", dm < 1e-14, f"{dm:.1e}")
    e0 = abs(ha["total_J"][0])
    de = np.max(np.abs(hb["total_J"] - ha["total_J"])) / e0
    c.check(f"{name}: total energy within 1e-10 of the initial", de < 1e-10, f"{de:.1e}")
    # Momentum scale: the total mass at the rms speed of the initial kinetic energy.
    p0 = np.sqrt(2 * ha["mass_g"][0] * 1e-3 * ha["kinetic_J"][0])
    dp = max(np.max(np.abs(hb[a] - ha[a])) for a in ("px", "py", "pz")) / p0
    c.check(f"{name}: momentum within 1e-10 of m v", dp < 1e-10, f"{dp:.1e}")
    fa, fb = kt.by_id(kt.frame(ref)), kt.by_id(kt.frame(out))
    same_ids = np.array_equal(fa["id"], fb["id"])
    c.check(f"{name}: the same particles at the end", same_ids, f"{len(fb['id'])} particles")
    if same_ids:
        dx = np.max(np.abs(fb["position"] - fa["position"])) / size
        c.check(f"{name}: final positions within 1e-9 of the body size", dx < 1e-9, f"{dx:.1e}")


# Ranks agree.
one, _ = k.run("oblique_1", oblique)
h1 = kt.history(one)
c.check("the scene fails elements by spall and shear, erodes them and has pairs in grace",
        h1["failed_spall"][-1] > 0 and h1["failed_shear"][-1] > 0 and h1["eroded"][-1] > 10 and h1["grace_pairs"].max() > 0,
        f"eroded {h1['eroded'][-1]:g}, grace pairs up to {h1['grace_pairs'].max():g}")
for n in (2, 3):
    out, log = k.run(f"oblique_{n}", oblique, mpi=n)
    s = kt.summary(out)
    c.check(f"{n} ranks: particles were migrated and the halo rebuilt", s["ranks"] == n and s["halo_builds"] > 1,
            f"{s['halo_builds']:g} halo builds, {s['migrated_particles']:g} particles migrated")
    agree(f"{n} ranks", one, out, oblique_size)

# The lattice volume (-kessler_element_volume lattice): the pairs of the ghosts in an owned
# particle's elements enter its forces through their volumes; the same checks, and the
# shuffled collision (a cached element response must be the one its stored state gives).
lattice = oblique + ["-kessler_element_volume", "lattice"]
one_l, _ = k.run("oblique_lattice_1", lattice)
hl = kt.history(one_l)
c.check("lattice volume: the scene fails and erodes elements", hl["eroded"][-1] > 10, f"eroded {hl['eroded'][-1]:g}")
out, _ = k.run("oblique_lattice_2", lattice, mpi=2)
agree("lattice volume, 2 ranks", one_l, out, oblique_size)
one_lc, _ = k.run("collision_lattice_1", collision + ["-kessler_element_volume", "lattice"])
out, _ = k.run("collision_lattice_2", collision + ["-kessler_element_volume", "lattice", "-kessler_partition", "shuffle",
                                                   "-kessler_balance_interval", "5"], mpi=2)
agree("lattice volume, shuffled on 2 ranks", one_lc, out, collision_size)

# Rebalancing mid-run.
out, log = k.run("oblique_2_rebalanced", oblique + ["-kessler_balance_interval", "100"], mpi=2)
s = kt.summary(out)
c.check("rebalanced: METIS repartitioned every 100 steps, printing imbalance and edge cut",
        s["repartitions"] >= 10 and log.count("imbalance") == s["repartitions"] and "edge cut" in log, f"{s['repartitions']:g} repartitions")
agree("rebalanced", one, out, oblique_size)

# Migration under stress.
one_c, _ = k.run("collision_1", collision)
hc = kt.history(one_c)
c.check("the collision erodes elements", hc["eroded"][-1] > 0, f"eroded {hc['eroded'][-1]:g}")
for n in (2, 3):
    out, _ = k.run(f"collision_{n}", collision + ["-kessler_partition", "shuffle", "-kessler_balance_interval", "5"], mpi=n)
    s = kt.summary(out)
    h = kt.history(out)
    particles = h["particles"][0]
    c.check(f"shuffled on {n} ranks: every particle changes rank every few steps",
            s["repartitions"] >= 150 and s["migrated_particles"] > 50 * particles,
            f"{s['repartitions']:g} repartitions, {s['migrated_particles']:g} migrations of {particles:g} particles")
    c.check(f"shuffled on {n} ranks: no particle lost", np.all(h["particles"] == particles), f"{h['particles'][-1]:g}")
    agree(f"shuffled on {n} ranks", one_c, out, collision_size)

# More ranks than occupied cells (two blocks of 8 cubes, 2 background cells, on 3 ranks): the idle
# rank takes part in every collective and the run ends as on one rank (it once hung).
few = k.opts("collision") + ["-left_spacing", "0.06", "-right_spacing", "0.06", "-left_size", "0.12,0.12,0.12",
                             "-right_size", "0.12,0.12,0.12", "-left_center", "-0.1,0,0", "-right_center", "0.1,0,0",
                             "-ts_max_time", "0.05"]
few_1, _ = k.run("few_cells_1", few, timeout=120)
few_3, log = k.run("few_cells_3", few, mpi=3, timeout=120)
c.check("3 ranks on 2 occupied cells: the run ends with exit 0 and leaves a rank idle", "2 cells" in log and "3 ranks" in log,
        [l for l in log.splitlines() if "balance at" in l][:1])
agree("3 ranks on 2 cells", few_1, few_3, 0.36)

# Restart on the same and on other numbers of ranks.
base = k.opts("oblique_small") + ["-kessler_symmetry", "y", "-ts_max_time", "0.3", "-kessler_output_interval", "0.1",
                                  "-kessler_checkpoint_interval", "0.07"]
whole, _ = k.run("whole_2", base, mpi=2)


def same_state(a, b):
    fa, fb = kt.by_id(kt.frame(a)), kt.by_id(kt.frame(b))
    keys = ["id", "position", "velocity", "density", "temperature", "damage", "effective_plastic_strain"]
    return fa["time_us"] == fb["time_us"] and all(np.array_equal(fa[key], fb[key]) for key in keys)


def restart_copy(name, src):
    """A folder with src's outputs up to its latest checkpoint but one (t = 0.21 us)."""
    dst = os.path.join(k.workdir, name)
    if os.path.exists(dst):
        shutil.rmtree(dst)
    shutil.copytree(src, dst)
    latest = sorted(glob.glob(os.path.join(dst, "checkpoint_*.h5")))[-1]
    os.remove(latest)  # the run goes on from the one before
    return dst


for n in (2, 3, 1):
    out = restart_copy(f"restart_{n}", whole)
    _, log = k.run(f"restart_{n}", base + ["-kessler_restart", out], mpi=n, fresh=False)
    c.check(f"restart on {n} ranks: from t = 0.21 us", "t = 0.21" in log, log.splitlines()[0] if log else "")
    if n == 2:
        c.check("restart on 2 ranks: history.csv identical to the uninterrupted run's",
                filecmp.cmp(os.path.join(whole, "history.csv"), os.path.join(out, "history.csv"), shallow=False), "")
        c.check("restart on 2 ranks: final state bit for bit", same_state(whole, out), "")
    else:
        agree(f"restart on {n} ranks", whole, out, oblique_size)

# SIGKILL between checkpoints, a torn checkpoint beside the last complete one.
killed = os.path.join(k.workdir, "killed_2")
if os.path.exists(killed):
    shutil.rmtree(killed)
cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-n", "2", k.exe] + base + [
    "-kessler_output_dir", killed, "-kessler_progress_interval", "0"]
p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
deadline = time.time() + 300
while time.time() < deadline and len(glob.glob(os.path.join(killed, "checkpoint_*.h5"))) < 2 and p.poll() is None:
    time.sleep(0.05)
killed_running = p.poll() is None
os.killpg(p.pid, signal.SIGKILL)
p.wait()
c.check("the 2-rank run was killed after its second checkpoint", killed_running, "")
with open(os.path.join(killed, "checkpoint_99999999.h5.tmp"), "wb") as f:
    f.write(b"\x89HDF\r\n\x1a\n torn")
_, log = k.run("killed_2", base + ["-kessler_restart", killed], mpi=2, fresh=False)
c.check("killed: the torn checkpoint is ignored with a message", "ignoring" in log and ".tmp" in log, "")
c.check("killed and restarted on 2 ranks: history.csv identical to the uninterrupted run's",
        filecmp.cmp(os.path.join(whole, "history.csv"), os.path.join(killed, "history.csv"), shallow=False), "")
c.check("killed and restarted on 2 ranks: final state bit for bit", same_state(whole, killed), "")

c.done()
