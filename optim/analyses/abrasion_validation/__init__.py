"""The validation against measured abrasion (block ``abrasion_validation``): the LEON-T tests at IDIADA.

- ``_spec``: the block; ``_proving_ground``: the tests' CSV files read, their sectors made drivable and
  the friction work per km of each wheel on them (``models.proving_ground``);
- ``_engine``: the study's car, each test's friction work per wheel, the coefficient fitted on the
  logarithms and each test's errors; ``_sections``: its typed section (results.json ``abrasion_validation``);
- ``_report``: its report text; ``_plots``: its figure;
- ``_stage``: the stage; ``optim.stages._abrasion_validation`` registers it.
"""

__all__: list[str] = []  # nothing re-exported: its modules are private
