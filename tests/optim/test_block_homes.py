"""Each stage's block lives in its feature's home, built from ``optim.schema``'s field types; the study
schema joins them through the stage registry, and ``optim.schema.<Name>`` still names each one."""
from __future__ import annotations

import importlib

import pytest

import optim.schema as schema
from optim.stages.registry import STAGES


@pytest.mark.parametrize("name", sorted(schema.BLOCK_HOMES))
def test_a_former_schema_name_is_the_class_at_its_home(name):
    home = importlib.import_module(schema.BLOCK_HOMES[name])
    assert getattr(schema, name) is getattr(home, name)
    assert getattr(home, name).__module__ == schema.BLOCK_HOMES[name]


def test_every_stage_block_is_the_one_the_study_schema_holds():
    fields = STAGES.study_schema().model_fields
    for key, block in STAGES.blocks().items():
        assert fields[key].annotation == block | None
        assert block.__module__ != "optim.schema"  # no stage's block is left in the core's schema


def test_an_unknown_name_is_still_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'NoSuchSpec'"):
        schema.NoSuchSpec  # noqa: B018
