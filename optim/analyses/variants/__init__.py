"""Variants: modified vehicles compared per axle under the paper's fixed-input comparison and the fair
fixed-path one, with a verdict on a claim, per tyre model.

- ``_stage``: the stage (block ``variants``, ``optim.analyses.variants._spec.VariantsSpec``), the engine that builds and
  optimises the variants, and its typed section; ``optim.stages._variants`` registers it;
- ``_verdicts``: the checks of a case's expectations and the verdict's reasons, from the numbers;
- ``_report``: its report text and PNG figures (matplotlib); ``_web``: its interactive figures in report.html.
"""

__all__: list[str] = []  # nothing re-exported: its modules are private
