"""Strong planar shock, al6061t6 onto al6061t6 at 2 km/s with the default lattice volume, in a
confined column (mirror planes two cells apart) and in a wide plate pair (quarter model, free
lateral edges 25 cells from the axis), each with a flyer and a target of whole cells at a = 0.04 cm
(kessler_testlib.plate_impact_args), measured on the axis (plate_shock) against the exact impedance
match of the linear Us-up Hugoniot (validation.md §1: up 1.000 km/s, Us 6.640 km/s,
rho/rho0 1.1773, sigma_zz 17.948 GPa):

- column, shock run 32 cells into the target: particle velocity, shock speed, density and the
  axial stress rho0 Us up within 2 %; the particle pressure within 2 % of sigma_zz - 2/3 sigma_eq
  (uniaxial strain, sigma_eq the measured equivalent stress: the material flows, so it is Y);
  rms scatter of the pressure below 10 % of its mean; no element failed in the compressed column;
- wide plate, 16 cells: the same, with the shock speed within 0.5 % of the column's at the same
  depth (the free edges leave the axis one-dimensional). The front's half-amplitude point needs
  about 30 cells of run to come within 2 % of Us (column: +2.1 % at 16 cells, +1.2 % at 32,
  +0.7 % at 64), so Us itself is judged in the column.

The bonded model in the same column: scatter 8.7 % and elements failing in the compression;
above 2 km/s both models lose the interface: docs/performance.md, strong shocks."""
import kessler_testlib as kt

k = kt.parse_args()
c = kt.Checks("strong shock")
a = 0.04
FLYER, TARGET, V = "al6061t6", "al6061t6", 2.0


def measure(name, wide, depth_cells, **kw):
    args, exact = kt.plate_impact_args(FLYER, TARGET, V, a, wide, depth_cells=depth_cells, frames=8, **kw)
    out, _ = k.run(name, args, timeout=1800)
    m = kt.plate_shock(out, a, exact)
    m["sigma"] = kt.HUGONIOT[TARGET][0] * m["Us"] * m["up"]
    m["summary"] = kt.summary(out)
    return m, exact


def state_checks(label, m, exact, with_Us):
    rel = lambda x, y: x / y - 1
    quantities = [("particle velocity", m["up"], exact["up"]), ("density", m["compression"], exact["compression"])]
    if with_Us:
        quantities += [("shock speed", m["Us"], exact["Us"]), ("axial stress rho0 Us up", m["sigma"], exact["sigma"])]
    for what, x, y in quantities:
        c.check(f"{label}: {what} within 2 % of the impedance match", abs(rel(x, y)) <= 0.02,
                f"{x:.4f} vs {y:.4f} ({100 * rel(x, y):+.2f} %)")
    expected = exact["sigma"] - 2.0 / 3.0 * m["sigma_eq"]
    c.check(f"{label}: pressure within 2 % of sigma_zz - 2/3 sigma_eq", abs(rel(m["P"], expected)) <= 0.02,
            f"{m['P']:.3f} vs {expected:.3f} GPa ({100 * rel(m['P'], expected):+.2f} %), sigma_eq {m['sigma_eq']:.3f} GPa, "
            f"{m['window']} particles")
    c.check(f"{label}: pressure scatter behind the front below 10 %", m["scatter"] < 0.10, f"{100 * m['scatter']:.1f} %")
    c.check(f"{label}: no element failed in the compressed column", m["damaged"] == 0, f"{m['damaged']} damaged particles")
    s = m["summary"]
    c.check(f"{label}: energy error below 1e-3", s["max_energy_error_relative"] < 1e-3, f"{s['max_energy_error_relative']:.2e}")


column, exact = measure("column", False, 32, flyer_cells=40, target_cells=48)
state_checks("column", column, exact, True)
column16, _ = measure("column16", False, 16)
wide, _ = measure("wide", True, 16)
state_checks("wide plate", wide, exact, False)
c.check("wide plate: shock speed within 0.5 % of the column's at the same depth",
        abs(wide["Us"] / column16["Us"] - 1) <= 0.005, f"{wide['Us']:.4f} vs {column16['Us']:.4f} km/s")
c.done()
