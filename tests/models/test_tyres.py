"""Tyre models: the PAC2002 Magic Formula against the formula evaluated by hand, and the .tir parser."""
from __future__ import annotations

import math
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from models.tyres import Linear, MagicFormula, Pac2002Lateral, TirError, parse

DATA = Path(__file__).resolve().parents[2] / "models" / "tyres" / "data"
TRUCK = dict(FNOMIN=35000.0, PCY1=1.5874, PDY1=0.73957, PDY2=-0.0750, PEY1=0.3756, PEY2=0.0, PEY3=0.2917,
             PKY1=-10.289, PKY2=3.3343, PHY1=0.0, PHY2=0.0, PVY1=0.0, PVY2=0.0)


def fy_by_hand(alpha, fz, c):
    """The PAC2002 pure lateral force, camber 0, written out with math (no casadi)."""
    fz0 = c["FNOMIN"]
    dfz = (fz - fz0) / fz0
    a = alpha + c["PHY1"] + c["PHY2"] * dfz
    cy = c["PCY1"]
    dy = (c["PDY1"] + c["PDY2"] * dfz) * fz
    ey = (c["PEY1"] + c["PEY2"] * dfz) * (1 - c["PEY3"] * math.copysign(1.0, a) if a != 0 else 1.0)
    ky = c["PKY1"] * fz0 * math.sin(2 * math.atan(fz / (c["PKY2"] * fz0)))
    by = ky / (cy * dy)
    return dy * math.sin(cy * math.atan(by * a - ey * (by * a - math.atan(by * a)))) + fz * (c["PVY1"] + c["PVY2"] * dfz)


def _f(tyre):
    a, fz = ca.SX.sym("a"), ca.SX.sym("fz")
    F = tyre.lateral_force(a, fz)
    return ca.Function("f", [a, fz], [F, ca.jacobian(F, a)])


@pytest.mark.parametrize("fz", [15e3, 30e3, 35e3, 50e3])
def test_small_slip_force_is_the_stiffness_formula(fz):
    """dFy/dalpha at 0 = PKY1*FNOMIN*sin(2 atan(Fz/(PKY2 FNOMIN))) (negative: TYDEX/ISO), and F ~ -C alpha."""
    tyre = MagicFormula(Pac2002Lateral(**TRUCK))
    K = TRUCK["PKY1"] * TRUCK["FNOMIN"] * math.sin(2 * math.atan(fz / (TRUCK["PKY2"] * TRUCK["FNOMIN"])))
    f = _f(tyre)
    assert float(f(0.0, fz)[1]) == pytest.approx(K, rel=1e-12)
    assert float(f(1e-6, fz)[0]) == pytest.approx(K * 1e-6, rel=1e-6)
    assert float(tyre.cornering_stiffness(fz)) == pytest.approx(-K, rel=1e-12)


@pytest.mark.parametrize("fz", [20e3, 35e3])
def test_peak_force_equals_Dy(fz):
    """max |Fy| over a dense slip scan equals D_y = (PDY1 + PDY2 dfz) Fz, on both sides."""
    tyre = MagicFormula(Pac2002Lateral(**TRUCK))
    Dy = (TRUCK["PDY1"] + TRUCK["PDY2"] * (fz - 35e3) / 35e3) * fz
    f = _f(tyre)

    def peak_of_scan(lo, hi):
        """max |Fy| on [lo, hi]: a scan every 1e-3 rad, then one every 2e-6 rad over the best point's two steps
        (finer than a single scan of 240 001 points, at a thirtieth of the evaluations)."""
        alpha = np.linspace(lo, hi, int(round((hi - lo) / 1e-3)) + 1)
        k = int(np.argmax(np.abs(np.array(f.map(alpha.size)(alpha, fz)[0]).ravel())))
        fine = np.linspace(alpha[max(k - 1, 0)], alpha[min(k + 1, alpha.size - 1)], 1001)
        return float(np.max(np.abs(np.array(f.map(fine.size)(fine, fz)[0]).ravel())))

    assert peak_of_scan(1e-6, 1.2) == pytest.approx(Dy, rel=1e-8)
    assert peak_of_scan(-1.2, -1e-6) == pytest.approx(Dy, rel=1e-8)
    assert float(tyre.peak_force(fz)) == pytest.approx(Dy, rel=1e-14)


def test_force_curve_matches_the_formula_by_hand_with_every_term():
    """A table of (alpha, Fz) -> Fy from the formula written out by hand, with shifts and load terms non-zero."""
    c = dict(TRUCK, PEY2=-0.1, PHY1=0.002, PHY2=-0.001, PVY1=0.01, PVY2=-0.005)
    tyre = MagicFormula(Pac2002Lateral(**c))
    f = _f(tyre)
    for alpha in (-0.3, -0.05, -0.01, 0.003, 0.02, 0.1, 0.4):
        for fz in (10e3, 35e3, 45e3):
            assert float(f(alpha, fz)[0]) == pytest.approx(fy_by_hand(alpha, fz, c), rel=1e-13, abs=1e-9)
    # a few values written down once from the hand formula (alpha [rad], Fz [N], Fy [N])
    for alpha, fz, fy in ((0.01, 35e3, fy_by_hand(0.01, 35e3, TRUCK)),):
        assert fy == pytest.approx(-1977.93, rel=1e-5)  # by hand: By = -4.823, E = 0.2660, sin(-0.076486) Dy
        assert float(_f(MagicFormula(Pac2002Lateral(**TRUCK)))(alpha, fz)[0]) == pytest.approx(fy, rel=1e-13)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_the_series_force_is_the_formula_s_taylor_polynomial_to_fifth_order(sign):
    """lateral_force_series is Fy to O(alpha^7): its error against the formula by hand falls 2^7-fold
    when alpha halves, with every term non-zero (shifts, load terms, the PEY3 sign on both sides)."""
    c = dict(TRUCK, PEY2=-0.1, PHY1=0.002, PHY2=-0.001, PVY1=0.01, PVY2=-0.005)
    tyre = MagicFormula(Pac2002Lateral(**c))
    fz = 30e3
    shy = c["PHY1"] + c["PHY2"] * (fz - c["FNOMIN"]) / c["FNOMIN"]
    errors = []
    for alpha_y in (0.016, 0.008, 0.004):
        a = sign * alpha_y - shy
        errors.append(abs(float(tyre.lateral_force_series(a, fz)) - fy_by_hand(a, fz, c)))
    assert errors[1] < errors[0] / 90 and errors[2] < errors[1] / 90  # 2^7 = 128 at the limit
    assert errors[0] < 1e-4 * abs(fy_by_hand(sign * 0.016 - shy, fz, c))
    lin = Linear(2e5)
    assert float(lin.lateral_force_series(0.01, fz)) == float(lin.lateral_force(0.01, fz))


def test_scaling_factors_act_as_in_pacejka():
    """LKY scales the stiffness, LMUY the peak, LFZO the nominal load."""
    base = MagicFormula(Pac2002Lateral(**TRUCK))
    assert float(MagicFormula(Pac2002Lateral(**TRUCK, LKY=1.2)).cornering_stiffness(30e3)) == pytest.approx(1.2 * float(base.cornering_stiffness(30e3)))
    assert float(MagicFormula(Pac2002Lateral(**TRUCK, LMUY=0.5)).peak_force(35e3)) == pytest.approx(0.5 * float(base.peak_force(35e3)))
    c2 = dict(TRUCK, FNOMIN=70000.0)
    assert float(MagicFormula(Pac2002Lateral(**TRUCK, LFZO=2.0)).cornering_stiffness(30e3)) == pytest.approx(
        float(MagicFormula(Pac2002Lateral(**c2)).cornering_stiffness(30e3)), rel=1e-14)


def test_force_is_twice_differentiable_at_zero_slip_despite_sign():
    """The sign(alpha) of the PEY3 term multiplies O(alpha^3): Fy'' is continuous at 0."""
    a = ca.SX.sym("a")
    F = MagicFormula(Pac2002Lateral(**TRUCK)).lateral_force(a, 30e3)
    d2 = ca.Function("d2", [a], [ca.hessian(F, a)[0]])
    assert abs(float(d2(1e-7)) - float(d2(-1e-7))) < 1e-3 * abs(float(ca.Function("d1", [a], [ca.jacobian(F, a)])(0)))


def test_linear_tyre():
    t = Linear(1.5e5, mu=0.8)
    assert float(t.lateral_force(0.01, 3e4)) == -1.5e3
    assert float(t.peak_force(3e4)) == pytest.approx(2.4e4)


TIR = """[MDI_HEADER]
FILE_TYPE = 'tir'
! : COMMENT : a test file
$ comment line
[UNITS]
force = 'newton'
[model]
Property_File_Format = 'PAC2002'   $ trailing comment
[DIMENSION]
UNLOADED_RADIUS = 0.5
[VERTICAL]
fnomin = 30000
[SCALING_COEFFICIENTS]
LKY = 0.9
[LATERAL_COEFFICIENTS]
PCY1 = 1.4
PDY1 = 0.8   $ peak
PDY2 = -0.05
PEY1 = 0.3
PEY2 = 0.01
PEY3 = 0.2
PKY1 = -11.0
PKY2 = 3.0
PHY1 = 0.001
PHY2 = 0.0
PVY1 = 0.0
pvy2 = 0.002
PKY3 = 0.5
"""


def test_parser_reads_a_file_the_test_writes(tmp_path):
    path = tmp_path / "t.tir"
    path.write_text(TIR)
    c = parse(path.read_text())
    assert (c.FNOMIN, c.PCY1, c.PDY1, c.PDY2, c.PEY1, c.PEY2, c.PEY3) == (30000.0, 1.4, 0.8, -0.05, 0.3, 0.01, 0.2)
    assert (c.PKY1, c.PKY2, c.PHY1, c.PVY2, c.PKY3) == (-11.0, 3.0, 0.001, 0.002, 0.5)
    assert c.LKY == 0.9 and c.LMUY == 1.0 and c.LFZO == 1.0  # scaling factors default to 1
    assert c.PVY3 == 0.0  # camber terms default to 0


@pytest.mark.parametrize("edit, key", [
    (("PDY2 = -0.05\n", ""), "PDY2"),
    (("'PAC2002'", "'MF62'"), "PROPERTY_FILE_FORMAT"),
    (("fnomin = 30000\n", ""), "FNOMIN"),
    (("PKY1 = -11.0", "PKY1 = 11.0"), "PKY1"),
    (("PCY1 = 1.4", "PCY1 = one"), "PCY1"),
    (("force = 'newton'", "force = 'kN'"), "FORCE"),
])
def test_parser_names_the_key_of_a_bad_file(edit, key):
    with pytest.raises(TirError, match=key):
        parse(TIR.replace(*edit))


@pytest.mark.parametrize("name", ["truck_315_80R22_5.tir", "van_225_75R16.tir"])
def test_shipped_files_parse_and_cite_their_source(name):
    text = (DATA / name).read_text()
    c = parse(text)
    assert "[source]" in text and "Chrono" in text
    assert c.PKY1 < 0


def test_shipped_truck_file_has_the_public_coefficients():
    c = parse((DATA / "truck_315_80R22_5.tir").read_text())
    for k, v in TRUCK.items():
        assert getattr(c, k) == v, k
    # per-tyre stiffness at 20 / 30 kN as quoted in vehicle-data.md: about 120 / 174 kN/rad
    t = MagicFormula(c)
    assert float(t.cornering_stiffness(20e3)) == pytest.approx(120e3, rel=0.01)
    assert float(t.cornering_stiffness(30e3)) == pytest.approx(174e3, rel=0.01)


@pytest.mark.parametrize("name,width,diameter", [
    ("truck_315_80R22_5.tir", 0.315, 22.5 * 0.0254 + 2 * 0.80 * 0.315),  # ETRTO 315/80R22.5 by hand: 1.0755 m
    ("van_225_75R16.tir", 0.225, 16 * 0.0254 + 2 * 0.75 * 0.225),  # 225/75R16: 0.7439 m
])
def test_shipped_files_carry_the_size_designation_dimensions(name, width, diameter):
    from models.tyres.data import shipped

    dims = shipped(name).dimensions
    assert dims.width == pytest.approx(width, abs=1e-12)
    assert 2 * dims.unloaded_radius == pytest.approx(diameter, abs=1e-9)


def test_dimensions_are_optional_and_must_be_positive():
    from models.tyres import TirError, dimensions

    assert dimensions("[MODEL]\nPROPERTY_FILE_FORMAT = 'PAC2002'\n").width is None
    with pytest.raises(TirError, match=r"\[DIMENSION\] WIDTH \(line 2\): must be > 0"):
        dimensions("[DIMENSION]\nWIDTH = -0.2\n")


def test_the_symbolic_route_is_the_formula_written_out():
    """On symbols a tyre's force is its casadi Function (built once per coefficient set, inlined at
    each call); on numbers the formula is evaluated directly. Both equal the formula by hand."""
    tyre = MagicFormula(Pac2002Lateral(**TRUCK))
    a, fz, s = ca.SX.sym("a"), ca.SX.sym("fz"), ca.SX.sym("s")
    f = ca.Function("f", [a, fz, s], [tyre.lateral_force(a, fz, s)])
    rng = np.random.default_rng(1)
    for alpha, load in zip(rng.uniform(-0.3, 0.3, 50), rng.uniform(5e3, 60e3, 50)):
        by_hand = fy_by_hand(alpha, load, TRUCK)
        assert float(f(alpha, load, 1.0)) == pytest.approx(by_hand, rel=1e-13, abs=1e-9)
        assert float(tyre.lateral_force(alpha, load)) == pytest.approx(by_hand, rel=1e-13, abs=1e-9)
    scaled = tyre.scaled(1.3)  # another coefficient set: its own Function
    assert float(ca.Function("g", [a, fz], [scaled.lateral_force(a, fz)])(0.01, 30e3)) != pytest.approx(
        float(f(0.01, 30e3, 1.0)), rel=1e-3)
