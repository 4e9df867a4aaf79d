"""Wear in physical units: rubber mass lost and tread life from friction work.

- rubber loss [kg] = abrasion coefficient k_A [kg/J] x friction work [J]
  (the energetic abrasion law used by RIVM's tyre-friction-abrasion model,
  which estimates k_A as measured abrasion [mg/km] over modelled friction work
  [J/km]);
- usable tread mass of an axle [kg] = n_tyres x rho x pi D w h (a tread band of
  diameter D, width w and usable depth h);
- tread life [km] = usable tread mass / rubber loss per km.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

MG_PER_KJ = 1e-9  # kg/J per mg/kJ


def tread_mass(count: ArrayLike, depth: ArrayLike, width: ArrayLike, diameter: ArrayLike, density: ArrayLike) -> np.ndarray:
    """Usable tread rubber of an axle's tyres [kg]."""
    return np.asarray(count) * density * np.pi * np.asarray(diameter) * np.asarray(width) * np.asarray(depth)


def rubber_loss_per_km(friction_work_per_km: ArrayLike, abrasion_mg_per_kJ: ArrayLike) -> np.ndarray:
    """Rubber lost per km [kg/km] from friction work per km [J/km]."""
    return np.asarray(friction_work_per_km) * abrasion_mg_per_kJ * MG_PER_KJ


def tread_life_km(friction_work_per_km: ArrayLike, abrasion_mg_per_kJ: ArrayLike, count: ArrayLike, depth: ArrayLike,
                  width: ArrayLike, diameter: ArrayLike, density: ArrayLike) -> np.ndarray:
    """km until the axle's tyres have lost their usable tread (inf where no friction work)."""
    loss = rubber_loss_per_km(friction_work_per_km, abrasion_mg_per_kJ)
    mass = tread_mass(count, depth, width, diameter, density)
    with np.errstate(divide="ignore"):
        return np.where(loss > 0, mass / np.where(loss > 0, loss, 1.0), np.inf)
