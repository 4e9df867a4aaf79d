"""The shipped .tir files (see each file's header for its sources); ``shipped(name)`` reads one."""
from __future__ import annotations

import hashlib
from importlib import resources

from models.tyres._magic_formula import MagicFormula
from models.tyres._tir import dimensions, parse

__all__ = ["CAR_245_40R18", "TRUCK_315_80R22_5", "VAN_225_75R16", "shipped"]


TRUCK_315_80R22_5 = "truck_315_80R22_5.tir"
VAN_225_75R16 = "van_225_75R16.tir"
CAR_245_40R18 = "car_245_40R18.tir"


def shipped(name: str) -> MagicFormula:
    data = resources.files(__name__).joinpath(name).read_bytes()
    text = data.decode("utf-8")
    return MagicFormula(parse(text), file=f"models/tyres/data/{name}", sha256=hashlib.sha256(data).hexdigest(),
                        dimensions=dimensions(text))
