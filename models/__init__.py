"""Physics of the tyre-wear engine: N-axle linear single-track model in casadi.

Pure: builds casadi expressions and functions from a vehicle description; no
files, YAML or solvers here."""
from models.vehicle import Axle, Vehicle, VehicleParams  # noqa: F401

__all__ = ["Axle", "Vehicle", "VehicleParams"]
