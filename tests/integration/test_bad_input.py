"""Bad input: a one-line "kessler: error:" message naming the option (or file) and what is wrong,
exit code 2, no PETSc traceback and no output directory left behind. A good run and -help are
checked too, so that the checks themselves can fail."""
import os
import re
import shutil
import subprocess

import kessler_testlib as kt

k = kt.parse_args()
c = kt.Checks("bad_input")

default = k.opts("default")
collision = k.opts("collision")

# Options files with a line that is not an option, and one that includes a missing file.
os.makedirs(k.workdir, exist_ok=True)
syntax_file = os.path.join(k.workdir, "syntax_error.opts")
with open(syntax_file, "w") as f:
    f.write("-scene_bodies a  # a comment\nshape box\n")
nesting_file = os.path.join(k.workdir, "nesting.opts")
with open(nesting_file, "w") as f:
    f.write("# includes a file that is not there\n-options_file " + os.path.join(k.workdir, "nosuch_nested.opts") + "\n")

# (name, command line, words the message must contain: the option or file, and what is wrong)
cases = [
    ("missing_options_file", ["-options_file", os.path.join(k.runs, "nosuch.opts")],
     ["nosuch.opts", "cannot open"]),
    ("options_file_without_name", ["-options_file"], ["-options_file", "without a file name"]),
    ("options_file_syntax_error", ["-options_file", syntax_file], ["syntax_error.opts line 2", "'shape' is not an option"]),
    ("options_file_nested_missing", ["-options_file", nesting_file], ["nosuch_nested.opts", "cannot open", "nesting.opts line 2"]),
    ("temperature_zero", collision + ["-left_temperature", "0"], ["-left_temperature", "must be > 0"]),
    ("ts_type_foo", collision + ["-ts_type", "foo"], ["-ts_type", "unknown value 'foo'", "euler, rk, ssp"]),
    ("ts_type_implicit", collision + ["-ts_type", "beuler"], ["-ts_type", "unknown value 'beuler'"]),
    ("ts_rk_type_foo", collision + ["-ts_rk_type", "foo"], ["-ts_rk_type", "unknown value 'foo'", "2a"]),
    ("ts_ssp_type_foo", collision + ["-ts_type", "ssp", "-ts_ssp_type", "foo"],
     ["-ts_ssp_type", "unknown value 'foo'", "rks3"]),
    ("ts_rk_type_with_euler", collision + ["-ts_type", "euler", "-ts_rk_type", "4"], ["-ts_rk_type", "applies to"]),
    ("ts_max_time_abc", collision + ["-ts_max_time", "abc"], ["-ts_max_time", "not a number"]),
    ("ts_max_steps_abc", collision + ["-ts_max_steps", "abc"], ["-ts_max_steps", "no integer value"]),
    ("ts_misspelt", collision + ["-ts_max_tme", "0.3"], ["-ts_max_tme", "unknown option"]),
    ("cfl_negative", collision + ["-kessler_cfl", "-1"], ["-kessler_cfl", "must be > 0"]),
    ("energy_error_limit_negative", collision + ["-kessler_energy_error_limit", "-1"], ["-kessler_energy_error_limit", "must be >= 0"]),
    ("cfl_no_value", collision + ["-kessler_cfl"], ["-kessler_cfl", "without a value"]),
    ("cfl_misspelt", collision + ["-kessler_cfll", "0.3"], ["-kessler_cfll", "unknown option"]),
    ("history_interval_zero", collision + ["-kessler_history_interval", "0"],
     ["-kessler_history_interval", "must be >= 1"]),
    ("diameter_zero", default + ["-projectile_diameter", "0"], ["-projectile_diameter", "must be > 0"]),
    ("size_zero", default + ["-plate_size", "1,0,1"], ["-plate_size", "> 0"]),
    ("spacing_negative", collision + ["-left_spacing", "-0.03"], ["-left_spacing", "must be > 0"]),
    ("spacing_too_large", default + ["-plate_spacing", "5"], ["-plate_spacing", "must not exceed", "one cell"]),
    ("velocity_two_numbers", default + ["-projectile_velocity", "1,2"], ["-projectile_velocity", "three"]),
    ("unknown_material", default + ["-projectile_material", "unobtainium"],
     ["-projectile_material", "unknown material 'unobtainium'", "al6061t6", "tungsten",
      "-material_unobtainium_eos mie_gruneisen|ideal_gas"]),
    ("unknown_shape", default + ["-projectile_shape", "cube"],
     ["-projectile_shape", "unknown value 'cube'", "sphere", "box", "cylinder", "hollow_sphere", "hollow_cylinder"]),
    ("unknown_eos", collision + ["-material_al6061t6_eos", "nonsense"],
     ["-material_al6061t6_eos", "unknown value 'nonsense'", "mie_gruneisen", "ideal_gas"]),
    ("eos_without_its_parameters", collision + ["-material_al6061t6_eos", "ideal_gas"],
     ["material 'al6061t6'", "ideal_gas EOS needs", "-material_al6061t6_gamma"]),
    ("ideal_gas_without_cv", collision + ["-left_material", "gas", "-material_gas_eos", "ideal_gas",
                                          "-material_gas_gamma", "1.4", "-material_gas_rho0", "0.01"],
     ["material 'gas'", "needs -material_gas_cv"]),
    ("eos_parameter_out_of_range", collision + ["-material_al6061t6_c0", "0"], ["-material_al6061t6_c0", "need > 0"]),
    ("misspelt_body", collision + ["-lft_spacing", "0.03"], ["-lft_spacing", "no body 'lft'"]),
    ("misspelt_body_strength", collision + ["-lft_strength", "false"], ["-lft_strength", "no body 'lft'"]),
    ("misspelt_body_velocity_sine", collision + ["-lft_velocity_sine", "1e-3,2,1"], ["-lft_velocity_sine", "no body 'lft'"]),
    ("negative_shear_modulus", collision + ["-material_al6061t6_G0", "-5"], ["-material_al6061t6_G0", "need >= 0"]),
    ("max_steps_zero", collision + ["-kessler_max_steps", "0"], ["-kessler_max_steps", "no step"]),
    ("output_interval_tiny", collision + ["-kessler_output_interval", "1e-12"], ["-kessler_output_interval", "frames"]),
    ("bodies_overlap", default + ["-projectile_center", "0,0,0"], ["-projectile_center", "overlap"]),
    ("body_cut_away_by_symmetry", default + ["-kessler_symmetry", "x", "-kessler_symmetry_origin", "5,0,0"],
     ["-kessler_symmetry_origin", "no particles"]),
    ("spacing_needs_too_much_memory", default + ["-projectile_spacing", "1e-5"], ["-projectile_spacing", "memory"]),
    ("no_scene", ["-ts_max_time", "0.01"], ["-scene_bodies", "missing"]),
    ("quadrature_foo", default + ["-kessler_element_quadrature", "foo"],
     ["-kessler_element_quadrature", "unknown value 'foo'", "stabilized"]),
    ("checkpoint_interval_negative", default + ["-kessler_checkpoint_interval", "-1"], ["-kessler_checkpoint_interval"]),
    ("checkpoint_keep_zero", default + ["-kessler_checkpoint_keep", "0"], ["-kessler_checkpoint_keep"]),
    ("restart_directory_without_checkpoints", default + ["-kessler_restart", k.runs], ["-kessler_restart", "no checkpoint"]),
    ("hourglass_fraction_above_one", default + ["-kessler_element_quadrature", "stabilized", "-kessler_hourglass_fraction", "2"],
     ["-kessler_hourglass_fraction", "above 1"]),
    ("output_dir_under_a_file", collision + ["-kessler_output_dir", os.path.join(k.runs, "collision.opts", "x")],
     ["-kessler_output_dir", "not a directory"]),
]

def run(name, args, output_dir=None, cwd=None):
    """kessler with args into workdir/name (or output_dir), as Kessler.run does, keeping the exit
    code and stdout / stderr apart. Returns (output dir, exit code, stdout, stderr)."""
    out = output_dir or os.path.join(k.workdir, name)
    if output_dir is None and os.path.exists(out):
        shutil.rmtree(out)
    cmd = [k.exe] + list(args) + ["-kessler_output_dir", out, "-kessler_progress_interval", "0"]
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=120, cwd=cwd)
    return out, p.returncode, p.stdout, p.stderr


for name, args, words in cases:
    output_dir = None
    if "-kessler_output_dir" in args:  # the case is about the output folder itself
        i = args.index("-kessler_output_dir")
        output_dir, args = args[i + 1], args[:i] + args[i + 2:]
    out, rc, stdout, stderr = run("bad_" + name, args, output_dir)
    text = stdout + stderr
    c.check(f"{name}: exit code 2", rc == 2, rc)
    errors = [line for line in stderr.splitlines() if line.startswith("kessler: error: ")]
    c.check(f"{name}: one 'kessler: error:' line on stderr", len(errors) == 1 and "error" not in stdout,
            errors or text[-300:])
    message = errors[0] if errors else text
    missing = [w for w in words if w not in message]
    c.check(f"{name}: the message names {words}", not missing, message if not missing else f"missing {missing}: {text!r}")
    c.check(f"{name}: no PETSc traceback", "PETSC ERROR" not in text, "PETSC ERROR" in text)
    c.check(f"{name}: no output directory", not os.path.exists(out), out)

# An output directory that existed before a bad run is kept as it was.
kept = os.path.join(k.workdir, "bad_existing_output_dir")
shutil.rmtree(kept, ignore_errors=True)
os.makedirs(kept)
with open(os.path.join(kept, "marker.txt"), "w") as f:
    f.write("kept\n")
out, rc, stdout, stderr = run("bad_existing_output_dir", collision + ["-kessler_cfl", "-1"], output_dir=kept)
c.check("existing output dir: exit code 2", rc == 2, rc)
c.check("existing output dir: still there with its files after a bad run",
        os.path.isfile(os.path.join(kept, "marker.txt")), sorted(os.listdir(kept)) if os.path.isdir(kept) else None)

# A nested output directory that does not exist: none of its levels are left behind.
nested_top = os.path.join(k.workdir, "bad_nested")
shutil.rmtree(nested_top, ignore_errors=True)
out, rc, stdout, stderr = run("bad_nested", default + ["-projectile_center", "0,0,0"],
                              output_dir=os.path.join(nested_top, "a", "b"))
c.check("nested output dir: exit code 2", rc == 2, rc)
c.check("nested output dir: no level created", not os.path.exists(nested_top), nested_top)

# -help: exit 0, kessler's options with defaults, nothing written.
p = subprocess.run([k.exe, "-help", "-kessler_output_dir", os.path.join(k.workdir, "help_output")],
                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=120, cwd=k.workdir)
c.check("-help: exit code 0", p.returncode == 0, p.returncode)
c.check("-help: lists -kessler_cfl with its default 0.3", re.search(r"-kessler_cfl <0\.3>", p.stdout) is not None,
        [l for l in p.stdout.splitlines() if "kessler_cfl" in l])
c.check("-help: lists -ts_type with the explicit types", re.search(r"-ts_type <rk>.*euler, rk, ssp", p.stdout) is not None,
        [l for l in p.stdout.splitlines() if "-ts_type" in l])
c.check("-help: no output directory", not os.path.exists(os.path.join(k.workdir, "help_output"))
        and not os.path.exists(os.path.join(k.workdir, "kessler_output")), os.listdir(k.workdir))

# A good run (the test library asserts exit code 0): every output file.
out, text = k.run("good_collision", collision + ["-ts_max_time", "0.002"], expect=0, timeout=300)
c.check("good run: no error message", "kessler: error" not in text, text.strip().splitlines()[-1:])
for f in ["history.csv", "particles.h5", "particles.xmf", "summary.json"]:
    c.check(f"good run: {f} written", os.path.isfile(os.path.join(out, f)), os.path.join(out, f))
if os.path.isfile(os.path.join(out, "summary.json")):
    s = kt.summary(out)
    c.check("good run: summary says t = 0.002 us", abs(s["time_us"] - 0.002) < 1e-9, s["time_us"])


# Options that do nothing are said on stderr (and the run goes on).
out, rc, stdout, stderr = run("idle_options", collision + ["-ts_max_time", "0.002", "-left_diameter", "0.1",
                                                           "-kessler_symmetry_origin", "0,0,0", "-material_al6061t6_b", "1.5",
                                                           "-material_al6061t6_eos", "mie_gruneisen"])
warnings = [l for l in stderr.splitlines() if l.startswith("kessler: warning: ")]
for words in (["-left_diameter", "does nothing for a box", "-left_size"], ["-kessler_symmetry_origin", "without -kessler_symmetry"],
              ["-material_al6061t6_b", "does nothing"]):
    c.check(f"an option that does nothing is warned about: {words[0]}", rc == 0 and any(all(w in l for w in words) for l in warnings),
            (rc, warnings))
c.check("a run without idle options warns of nothing", "warning" not in text, "")

# The XDMF names the units of its attributes (ParaView shows the names).
xmf = open(os.path.join(out, "particles.xmf")).read() if rc == 0 else ""
c.check("XDMF: velocity [km/s], pressure [GPa], density [g/cm^3] with units information",
        all(f'Name="{n}"' in xmf for n in ("velocity [km/s]", "pressure [GPa]", "density [g/cm^3]"))
        and '<Information Name="units" Value="km/s"/>' in xmf, "")

# -kessler_max_steps ends the run even when a checkpoint falls on the same step.
out, rc, stdout, stderr = run("max_steps_with_checkpoints", collision + ["-kessler_max_steps", "25",
                                                                         "-kessler_checkpoint_interval", "0.00001"])
steps = kt.summary(out)["steps"] if rc == 0 else None
c.check("-kessler_max_steps 25 with a checkpoint every step: 25 steps", rc == 0 and steps == 25, (rc, steps))
c.done()
