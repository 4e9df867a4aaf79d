"""The turning-circle stage's report text, from its typed section."""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

from models.turning import PBS_RADIUS

if TYPE_CHECKING:
    from models.vehicle import Vehicle
    from optim.analyses.turning_circle._sections import TurningCircle, TurningCircleResult


def _row(name: str, d: TurningCircle) -> str:
    eu = d.eu_96_53
    verdict = "passes" if eu.passes else "fails"
    return (f"| {name} | {d.kerb_to_kerb_radius:.2f} | {d.wall_to_wall_radius:.2f} | {d.inner_radius:.2f} | "
            f"{d.swept_path.swept_width:.2f} | {d.swept_path.swept_width_steer_tyre_guided:.2f} | "
            f"{verdict}: {eu.reason} |")


def markdown(r: TurningCircleResult, vehicle: Vehicle) -> str:
    locks = ", ".join(f"{a.name} {a.max_steer_deg:g} deg" for a in vehicle.axles if a.max_steer_deg is not None)
    b = vehicle.body
    assert b is not None, "the stage applies only to a vehicle with a body (applies)"
    rows = ["| design | kerb to kerb [m] | wall to wall [m] | inner [m] | swept width, 90 deg turn [m] "
            "| swept width, steer-tyre guided [m] | EU 96/53/EC (12.5 m / 5.3 m) |",
            "|---|---|---|---|---|---|---|", _row("study vehicle", r)]
    if r.optimum is not None:
        rows.append(_row("optimum", r.optimum))
    return "\n\n".join([
        "## Turning circle and low-speed swept path",
        f"At full lock of the inner road wheel (locks: {locks}) at walking pace; body {b.length:g} x {b.width:g} m, "
        f"{b.front_overhang:g} m ahead of the first axle. The turn centre lies {abs(r.turn_centre_x):.2f} m "
        f"{'behind' if r.turn_centre_x < 0 else 'ahead of'} the CG and {r.turn_centre_y:.2f} m to its side; the CG's "
        f"tightest path has a {r.cg_path_radius:.2f} m radius (steering input {math.degrees(r.steer_input):.2f} deg).",
        "\n".join(rows),
        f"Swept width: a 90 deg turn whose guide (the front outer body corner; or the outer steer tyre, as the "
        f"performance-based standards' low-speed swept path) follows a {PBS_RADIUS:g} m arc, the rear a no-slip "
        "tractrix (docs/vehicle-geometry.md). Basis: " + r.basis + ".",
    ])
