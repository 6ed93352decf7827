"""Checkpoint and restart (runs/oblique_small.opts to 0.4 us: strength, failure, erosion and pairs
in grace after 0.2 us).

- Checkpoints leave the run as it is: history.csv with checkpoints every 0.07 us is the file
  of a run without them, byte for byte.
- A run stopped at 0.32 us and restarted from its latest checkpoint (0.28 us, erosion under way)
  ends as the uninterrupted run: history.csv byte for byte, final particle state bit for bit,
  the same particle outputs; the last -kessler_checkpoint_keep checkpoints are kept.
- A run killed with SIGKILL restarts from the directory's latest complete checkpoint, ignoring
  (with a message) a torn one, and ends as the uninterrupted run.
- Bad restart input (no such file, a truncated file, an HDF5 file that is not a checkpoint,
  a checkpoint of another scene, the same bodies with another spacing, velocity, strength,
  material parameter or model option, a checkpoint whose failure criteria differ from this
  kessler's, a checkpoint whose layout lacks an entry or has one this kessler does not write or
  fewer failure columns, a layout that names entries the file does not hold) stops with exit
  code 2 and a message naming the problem, and leaves the output directory as it was.
- A version-2 checkpoint (before checkpoints recorded their layout) restarts as before.
- A restart may change the run control: the end time, the output interval, the integrator and
  its subtype, the step factor, the neighbour list's skin.
- A fresh run into a directory that holds another run's checkpoints refuses (exit 2, naming
  them) and leaves them; with -kessler_replace_checkpoints it runs and they are gone.
These run the bonded model (-kessler_element_volume bonded), whose erosion leaves pairs in grace
by 0.2 us; the default lattice volume is checked too: stopped at 0.32 us and restarted, it ends
bit for bit as its uninterrupted run."""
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
c = kt.Checks("restart")
scene = k.opts("oblique_small") + ["-ts_max_time", "0.4", "-kessler_output_interval", "0.1"]
base = scene + ["-kessler_element_volume", "bonded"]
lattice_base = scene  # the default volume
ckpt = ["-kessler_checkpoint_interval", "0.07"]


def same_state(a, b):
    fa, fb = kt.by_id(kt.frame(a)), kt.by_id(kt.frame(b))
    keys = ["id", "position", "velocity", "density", "temperature", "damage", "effective_plastic_strain"]
    return fa["time_us"] == fb["time_us"] and all(np.array_equal(fa[key], fb[key]) for key in keys)


def frame_times(out):
    return [kt.frame(out, g)["time_us"] for g in kt.frames(out)]


whole, _ = k.run("whole", base + ckpt)
plain, _ = k.run("plain", base)
c.check("checkpoints leave the run as it is (history.csv identical)",
        filecmp.cmp(os.path.join(whole, "history.csv"), os.path.join(plain, "history.csv"), shallow=False), "")
kept = sorted(os.path.basename(p) for p in glob.glob(os.path.join(whole, "checkpoint_*.h5")))
c.check("the last 2 checkpoints are kept", len(kept) == 2 and not glob.glob(os.path.join(whole, "*.tmp")), str(kept))
h = kt.history(whole)
c.check("the run erodes elements and has pairs in grace after 0.2 us",
        h["eroded"][-1] > 0 and h["grace_pairs"][(h["time_us"] > 0.25) & (h["time_us"] < 0.3)].max() > 0,
        f"eroded {h['eroded'][-1]:g}")

def stopped_and_restarted(label, name, args, whole):
    """Stopped at 0.32 us, restarted from its latest checkpoint (0.28 us): as the whole run."""
    part, _ = k.run(name, args + ckpt + ["-ts_max_time", "0.32"])
    _, log = k.run(name, args + ckpt + ["-kessler_restart", part], fresh=False)
    c.check(f"{label}: from the latest checkpoint", "t = 0.28" in log, log.splitlines()[0] if log else "")
    c.check(f"{label}: history.csv identical to the uninterrupted run's",
            filecmp.cmp(os.path.join(whole, "history.csv"), os.path.join(part, "history.csv"), shallow=False), "")
    c.check(f"{label}: final state bit for bit", same_state(whole, part), "")
    c.check(f"{label}: the same particle outputs", frame_times(part) == frame_times(whole), str(frame_times(part)))


stopped_and_restarted("restart", "part", base, whole)
# The lattice volume: the same restart, bit for bit.
lwhole, _ = k.run("lattice_whole", lattice_base + ckpt)
stopped_and_restarted("lattice volume", "lattice_part", lattice_base, lwhole)

# Killed (SIGKILL) after its third checkpoint; a torn checkpoint is left beside it.
killed = os.path.join(k.workdir, "killed")
shutil.rmtree(killed, ignore_errors=True)
p = subprocess.Popen([k.exe] + base + ckpt + ["-kessler_output_dir", killed, "-kessler_progress_interval", "0"],
                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
deadline = time.time() + 600
def checkpoint_steps():
    return [int(os.path.basename(f)[11:19]) for f in glob.glob(os.path.join(killed, "checkpoint_*.h5"))]
while time.time() < deadline and p.poll() is None and max(checkpoint_steps(), default=0) < 2200:  # 0.21 us
    time.sleep(0.05)
time.sleep(1.0)  # between checkpoints
c.check("killed: the run was still going when killed", p.poll() is None, "")
p.send_signal(signal.SIGKILL)
p.wait()
latest = sorted(glob.glob(os.path.join(killed, "checkpoint_*.h5")))[-1]
with open(os.path.join(killed, "checkpoint_99999999.h5.tmp"), "wb") as f:
    f.write(b"\x89HDF\r\n\x1a\n torn")
_, log = k.run("killed", base + ckpt + ["-kessler_restart", killed], fresh=False)
c.check("killed: the torn checkpoint is ignored with a message", "ignoring" in log and "99999999" in log,
        [l for l in log.splitlines() if "ignoring" in l][:1])
c.check("killed: restarted from the latest complete checkpoint", os.path.basename(latest) in log, os.path.basename(latest))
c.check("killed: history.csv identical to the uninterrupted run's",
        filecmp.cmp(os.path.join(whole, "history.csv"), os.path.join(killed, "history.csv"), shallow=False), "")
c.check("killed: final state bit for bit", same_state(whole, killed), "")

# Bad restart input: exit 2, a message, the output directory untouched.
victim = os.path.join(k.workdir, "victim")
shutil.rmtree(victim, ignore_errors=True)
shutil.copytree(whole, victim)
before = {f: open(os.path.join(victim, f), "rb").read() for f in os.listdir(victim)}
truncated = os.path.join(k.workdir, "truncated.h5")
data = open(os.path.join(whole, kept[-1]), "rb").read()
with open(truncated, "wb") as f:
    f.write(data[: len(data) // 2])
cases = [
    ("missing file", base + ["-kessler_restart", os.path.join(k.workdir, "no_such.h5")], "does not exist"),
    ("truncated file", base + ["-kessler_restart", truncated], "truncated"),
    ("foreign HDF5 file", base + ["-kessler_restart", os.path.join(whole, "particles.h5")], "not a kessler checkpoint"),
    ("another scene", k.opts("default") + ["-kessler_element_volume", "bonded", "-kessler_restart", os.path.join(whole, kept[-1])], "bodies"),
]
# A checkpoint with another set of failure criteria (one column fewer, as an older kessler with
# fewer criteria would write): refused, never read out of bounds.
fewer = os.path.join(k.workdir, "fewer_criteria.h5")
shutil.copy(os.path.join(whole, kept[-1]), fewer)
import h5py  # noqa: E402
with h5py.File(fewer, "r+") as f:
    failed = np.array(f["failed"])
    del f["failed"]
    f["failed"] = failed[:, :-1]
    names = f.attrs["failure_modes"]
    names = names.decode() if isinstance(names, bytes) else str(names)
    f.attrs["failure_modes"] = np.bytes_(",".join(names.split(",")[:-1]))  # fixed-length, as kessler writes
latest_ckpt = os.path.join(whole, kept[-1])


def text_attr(f, name):
    v = f.attrs[name]
    return v.decode() if isinstance(v, bytes) else str(v)


def edited(name, edit):
    """A copy of the latest checkpoint, changed by edit(the open h5py file)."""
    path = os.path.join(k.workdir, name + ".h5")
    shutil.copy(latest_ckpt, path)
    with h5py.File(path, "r+") as f:
        edit(f)
    return path


def without_entry(f, entry):
    """As a kessler without the entry would write: neither in the file nor in its layout."""
    del f.attrs[entry]
    f.attrs["layout"] = np.bytes_(",".join(e for e in text_attr(f, "layout").split(",") if e != entry))


def as_version2(f):
    """As kessler wrote checkpoints before they recorded their layout (and before the -ts_ subtypes
    were run control: its scene options name them)."""
    del f.attrs["layout"]
    f.attrs["version"] = np.int64(2)
    options = text_attr(f, "scene_options")
    if "ts_rk_type" not in options:
        f.attrs["scene_options"] = np.bytes_(options + "ts_rk_type 2a\nts_ssp_type rks2\n")


def fewer_failure_columns(f):
    failed = np.array(f["failed"])
    del f["failed"]
    f["failed"] = failed[:, :-1]
    as_version2(f)


with h5py.File(latest_ckpt, "r") as f:
    n_failed = f["failed"].shape[1]
    layout = text_attr(f, "layout").split(",")
c.check("the checkpoint records its layout (version 3)", "damage_energy" in layout and f"failed[{n_failed}]:int" in layout,
        layout[:5])
cases += [
    ("a record's entry missing from file and layout", base + ["-kessler_restart", edited("lacks_entry", lambda f: without_entry(f, "damage_energy"))],
     "lacks damage_energy"),
    ("a record's entry missing from the file only", base + ["-kessler_restart", edited("torn_entry", lambda f: f.attrs.__delitem__("plastic_work"))],
     "its layout names entries it does not hold: plastic_work"),
    ("an entry this kessler does not write", base + ["-kessler_restart", edited("extra_entry", lambda f: (
        f.attrs.__setitem__("initial_magnetic", 0.0), as_version2(f)))], "it has initial_magnetic"),
    ("fewer failure columns, same criteria (version 2)", base + ["-kessler_restart", edited("fewer_columns", fewer_failure_columns)],
     f"lacks failed[{n_failed}]:int"),

    ("another spacing", base + ["-ball_spacing", "0.031", "-kessler_restart", latest_ckpt], "-ball_spacing 0.031 (checkpoint: 0.03)"),
    ("another velocity", base + ["-ball_velocity", "2,0,-2", "-kessler_restart", latest_ckpt], "-ball_velocity"),
    ("strength off", base + ["-plate_strength", "false", "-kessler_restart", latest_ckpt], "-plate_strength false (checkpoint: true)"),
    ("another material parameter", base + ["-material_al6061t6_Y0", "0.3", "-kessler_restart", latest_ckpt], "-material_al6061t6_Y0"),
    ("another model option", scene + ["-kessler_restart", latest_ckpt], "-kessler_element_volume lattice (checkpoint: bonded)"),
    ("fewer failure criteria", base + ["-kessler_restart", fewer], "failure criteria"),
    ("restart without a value", base + ["-kessler_restart"], "without a value"),
]
for name, args, words in cases:
    _, log = k.run("victim", args, expect=2, fresh=False)
    after = {f: open(os.path.join(victim, f), "rb").read() for f in os.listdir(victim)}
    c.check(f"bad restart ({name}): exit 2 and a message saying '{words}'", "error" in log and words in log,
            log.strip().splitlines()[-1] if log.strip() else "")
    c.check(f"bad restart ({name}): the output directory is unchanged", after == before, "")

# Run control may change on a restart: a later end time and another output interval.
_, log = k.run("victim", base + ["-ts_max_time", "0.42", "-kessler_output_interval", "0.05", "-kessler_restart", latest_ckpt],
               fresh=False)
c.check("a restart may change the end time and the output interval", "restart from" in log, log.strip().splitlines()[-1:])
# ... and the integrator with its subtype, the step factor and the neighbour list's skin.
_, log = k.run("victim", base + ["-ts_max_time", "0.36", "-ts_type", "rk", "-ts_rk_type", "3", "-kessler_cfl", "0.25",
                                 "-kessler_skin", "0.4", "-kessler_restart", latest_ckpt], fresh=False)
c.check("a restart may change -ts_rk_type, -kessler_cfl and -kessler_skin", "restart from" in log, log.strip().splitlines()[-1:])

# A version-2 checkpoint (no recorded layout) is read by its contents: the run goes on as the
# uninterrupted one.
older = os.path.join(k.workdir, "older")
shutil.rmtree(older, ignore_errors=True)
shutil.copytree(whole, older)
v2 = edited("version2", as_version2)
_, log = k.run("older", base + ["-kessler_restart", v2], fresh=False)
c.check("a version-2 checkpoint restarts and goes on as the uninterrupted run (history.csv identical)",
        "restart from" in log and filecmp.cmp(os.path.join(whole, "history.csv"), os.path.join(older, "history.csv"), shallow=False),
        log.strip().splitlines()[-1:])

# A fresh run into a directory with another run's checkpoints: refused, the checkpoints kept.
holder = os.path.join(k.workdir, "holder")
shutil.rmtree(holder, ignore_errors=True)
shutil.copytree(whole, holder)
held = sorted(glob.glob(os.path.join(holder, "checkpoint_*.h5")))
_, log = k.run("holder", base + ["-ts_max_time", "0.01"], expect=2, fresh=False)
c.check("fresh run into a directory with checkpoints: exit 2 naming them", os.path.basename(held[0]) in log,
        log.strip().splitlines()[-1:])
c.check("fresh run into a directory with checkpoints: they are kept",
        sorted(glob.glob(os.path.join(holder, "checkpoint_*.h5"))) == held, "")
_, log = k.run("holder", base + ["-ts_max_time", "0.01", "-kessler_replace_checkpoints"], expect=0, fresh=False)
c.check("-kessler_replace_checkpoints: the run goes and the old checkpoints are gone",
        not glob.glob(os.path.join(holder, "checkpoint_*.h5")), sorted(os.listdir(holder)))
c.done()
