"""Strong planar shock, al6061t6 onto al6061t6 at 8 km/s (117 GPa) as a wide plate pair (quarter
model, free lateral edges 25 cells from the axis, a = 0.04 cm, shock run 16 cells), the checks of
test_strong_shock.py. A known deviation (docs/validation.md): the column meets them, but in the
wide plate the impact interface, where the two bodies' lattices meet corner on corner, slips
sideways by most of a cell after about 0.5 us and releases the shock (particle velocity -7 to
-10 %, elements failing in the compression). Not part of the suite; run it by hand with
  /usr/bin/python3 tests/integration/test_strong_shock_wide.py --kessler build/kessler --runs runs --workdir /tmp/wide"""
import kessler_testlib as kt

k = kt.parse_args()
c = kt.Checks("strong shock, wide plate")
a = 0.04
wide, exact = kt.strong_shock_run(k, "wide_8", "al6061t6", "al6061t6", 8.0, a, True, 16)
kt.strong_shock_checks(c, "8 km/s wide plate", wide, exact, False)
c.done()
