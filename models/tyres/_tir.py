"""Parser of TYDEX/ADAMS tyre property files (``.tir``): text in, typed PAC2002 lateral coefficients out.

Only what the pure side-slip lateral force at zero camber needs is read::

    [MODEL]                 PROPERTY_FILE_FORMAT = 'PAC2002'
    [UNITS]                 (optional) must be SI: newton, meter, radian
    [VERTICAL]              FNOMIN
    [SCALING_COEFFICIENTS]  LFZO LCY LMUY LEY LKY LHY LVY   (each defaults to 1)
    [LATERAL_COEFFICIENTS]  PCY1 PDY1 PDY2 PEY1 PEY2 PEY3 PKY1 PKY2 PHY1 PHY2 PVY1 PVY2 (required)
                            PDY3 PEY4 PKY3 PHY3 PVY3 PVY4 (camber terms; default 0, unused at camber 0)

``$`` starts a comment anywhere on a line, ``!`` a comment line; keys and
section names are case-insensitive; other sections are read but not needed.
FNOMIN may also sit in [MODEL] or [DIMENSION] (older files). ``dimensions(text)``
reads [DIMENSION] UNLOADED_RADIUS and WIDTH (optional; the route stage's tread
life takes its diameter and tread width from them).
Every problem raises ``TirError`` whose message names the key (and line).
No file I/O here: the caller reads the text.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, fields

SUPPORTED_FORMATS = ("PAC2002",)
REQUIRED = ("PCY1", "PDY1", "PDY2", "PEY1", "PEY2", "PEY3", "PKY1", "PKY2", "PHY1", "PHY2", "PVY1", "PVY2")
CAMBER = ("PDY3", "PEY4", "PKY3", "PHY3", "PVY3", "PVY4")
SCALING = ("LFZO", "LCY", "LMUY", "LEY", "LKY", "LHY", "LVY")
SI_UNITS = {"LENGTH": ("meter", "metre", "m"), "FORCE": ("newton", "n"), "ANGLE": ("radian", "radians", "rad")}


class TirError(ValueError):
    """A .tir file that cannot be used; the message names the key."""


@dataclass(frozen=True)
class Pac2002Lateral:
    """PAC2002 pure-side-slip lateral coefficients (TYDEX/ISO signs: PKY1 < 0), SI units."""

    FNOMIN: float
    PCY1: float
    PDY1: float
    PDY2: float
    PEY1: float
    PEY2: float
    PEY3: float
    PKY1: float
    PKY2: float
    PHY1: float
    PHY2: float
    PVY1: float
    PVY2: float
    PDY3: float = 0.0
    PEY4: float = 0.0
    PKY3: float = 0.0
    PHY3: float = 0.0
    PVY3: float = 0.0
    PVY4: float = 0.0
    LFZO: float = 1.0
    LCY: float = 1.0
    LMUY: float = 1.0
    LEY: float = 1.0
    LKY: float = 1.0
    LHY: float = 1.0
    LVY: float = 1.0

    def to_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass(frozen=True)
class Dimensions:
    """[DIMENSION] of a .tir file [m]; None where the file does not give the key."""

    unloaded_radius: float | None = None
    width: float | None = None


def dimensions(text: str) -> Dimensions:
    """UNLOADED_RADIUS and WIDTH of a .tir file's text (each must be > 0 where given)."""
    dim = sections(text).get("DIMENSION", {})
    values = {}
    for key in ("UNLOADED_RADIUS", "WIDTH"):
        if key in dim:
            value = _number("DIMENSION", key, *dim[key])
            if value <= 0:
                raise TirError(f"[DIMENSION] {key} (line {dim[key][1]}): must be > 0")
            values[key.lower()] = value
    return Dimensions(**values)


_SECTION = re.compile(r"^\[\s*([A-Za-z0-9_]+)\s*\]$")
_ENTRY = re.compile(r"^([A-Za-z][A-Za-z0-9_]*)\s*=\s*(.*)$")


def sections(text: str) -> dict[str, dict[str, tuple[str, int]]]:
    """{SECTION: {KEY: (raw value, line number)}}, names upper-cased, comments removed."""
    out: dict[str, dict[str, tuple[str, int]]] = {}
    current = None
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.split("$", 1)[0].strip()
        if not line or line.startswith("!"):
            continue
        m = _SECTION.match(line)
        if m:
            current = out.setdefault(m.group(1).upper(), {})
            continue
        m = _ENTRY.match(line)
        if m is None:
            if current is None:
                continue  # free text before the first section
            raise TirError(f"line {lineno}: cannot read it (expected KEY = value)")
        if current is None:
            raise TirError(f"line {lineno}: key {m.group(1).upper()} outside any [SECTION]")
        current[m.group(1).upper()] = (m.group(2).strip(), lineno)
    return out


def _number(section: str, key: str, raw: str, lineno: int) -> float:
    try:
        value = float(raw.strip().strip("'\""))
    except ValueError:
        raise TirError(f"[{section}] {key} (line {lineno}): '{raw}' is not a number") from None
    if value != value or value in (float("inf"), float("-inf")):
        raise TirError(f"[{section}] {key} (line {lineno}): must be finite")
    return value


def _string(raw: str) -> str:
    return raw.strip().strip("'\"").strip()


def parse(text: str) -> Pac2002Lateral:
    """The PAC2002 lateral coefficients of a .tir file's text (see the module docstring)."""
    sec = sections(text)
    model = sec.get("MODEL", {})
    if "PROPERTY_FILE_FORMAT" not in model:
        raise TirError("[MODEL] PROPERTY_FILE_FORMAT is missing (need 'PAC2002')")
    fmt_raw, fmt_line = model["PROPERTY_FILE_FORMAT"]
    fmt = _string(fmt_raw).upper()
    if fmt not in SUPPORTED_FORMATS:
        raise TirError(f"[MODEL] PROPERTY_FILE_FORMAT (line {fmt_line}): '{_string(fmt_raw)}' is not supported (supported: {', '.join(SUPPORTED_FORMATS)})")
    for key, allowed in SI_UNITS.items():
        if key in sec.get("UNITS", {}):
            raw, lineno = sec["UNITS"][key]
            if _string(raw).lower() not in allowed:
                raise TirError(f"[UNITS] {key} (line {lineno}): '{_string(raw)}' is not supported (need {allowed[0]})")
    values: dict[str, float] = {}
    for name in ("VERTICAL", "MODEL", "DIMENSION"):
        if "FNOMIN" in sec.get(name, {}):
            values["FNOMIN"] = _number(name, "FNOMIN", *sec[name]["FNOMIN"])
            break
    else:
        raise TirError("[VERTICAL] FNOMIN is missing")
    lateral = sec.get("LATERAL_COEFFICIENTS", {})
    for key in REQUIRED + CAMBER:
        if key in lateral:
            values[key] = _number("LATERAL_COEFFICIENTS", key, *lateral[key])
        elif key in REQUIRED:
            raise TirError(f"[LATERAL_COEFFICIENTS] {key} is missing")
    scaling = sec.get("SCALING_COEFFICIENTS", {})
    for key in SCALING:
        if key in scaling:
            values[key] = _number("SCALING_COEFFICIENTS", key, *scaling[key])
    if "LKY" not in scaling and "LKYA" in scaling:  # name used by some MF 5.x files
        values["LKY"] = _number("SCALING_COEFFICIENTS", "LKYA", *scaling["LKYA"])
    coeffs = Pac2002Lateral(**values)
    _check(coeffs)
    return coeffs


def _check(c: Pac2002Lateral) -> None:
    if c.FNOMIN <= 0:
        raise TirError(f"[VERTICAL] FNOMIN must be positive (got {c.FNOMIN:g})")
    if c.PKY1 >= 0:
        raise TirError(f"[LATERAL_COEFFICIENTS] PKY1 must be negative (TYDEX/ISO sign convention; got {c.PKY1:g})")
    if c.PKY2 == 0 or c.PCY1 <= 0 or c.PDY1 == 0:
        bad = "PKY2" if c.PKY2 == 0 else ("PCY1" if c.PCY1 <= 0 else "PDY1")
        raise TirError(f"[LATERAL_COEFFICIENTS] {bad} must be non-zero{' and positive' if bad == 'PCY1' else ''}")
    # the Magic Formula's curvature factor E must not exceed 1 (else sin(C atan(B x - E (B x - atan(B x)))) turns
    # back on itself): checked at the nominal load for both signs of slip, where E = PEY1 (1 -+ PEY3) LEY
    e_max = c.PEY1 * (1 + abs(c.PEY3)) * c.LEY
    if not e_max <= 1:
        raise TirError(f"[LATERAL_COEFFICIENTS] PEY1 = {c.PEY1:g}: the curvature factor E = PEY1 (1 + |PEY3|) LEY = "
                       f"{e_max:.4g} exceeds 1 at the nominal load; the Magic Formula needs E <= 1")
    for key in ("LFZO", "LCY", "LMUY", "LKY"):
        if getattr(c, key) <= 0:
            raise TirError(f"[SCALING_COEFFICIENTS] {key} must be positive (got {getattr(c, key):g})")
