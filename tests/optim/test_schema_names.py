"""The study schema names what the registries hold: design variables (``optim.variables.KINDS``) and the
search's samplers (``optim.search._samplers.SAMPLERS``), every one accepted and nothing else."""
from __future__ import annotations

import sys
from typing import get_args

import pytest
from pydantic import ValidationError

from optim.schema import SearchSpec, VariableSpec
from optim.search import SAMPLERS
from optim.variables import KINDS


def test_the_schema_names_the_registries():
    assert get_args(VariableSpec.model_fields["name"].annotation) == tuple(KINDS)
    assert get_args(SearchSpec.model_fields["sampler"].annotation) == tuple(SAMPLERS)
    for name in SAMPLERS:
        assert SearchSpec(sampler=name).sampler == name
    with pytest.raises(ValidationError, match="'tpe', 'cmaes', 'random' or 'grid'"):
        SearchSpec(sampler="nelder_mead")


def test_naming_the_samplers_does_not_import_optuna():
    import subprocess

    code = "import sys, optim.schema; print('optuna' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip() == "False"
