"""Variants: modified vehicles compared per axle under the paper's fixed-input comparison and the fair
fixed-path one, with a verdict on a claim, per tyre model.

- ``stage``: the stage (block ``variants``, ``optim.analyses.variants.spec.VariantsSpec``), the engine that builds and
  optimises the variants, and its typed section; ``optim.stages.variants`` registers it;
- ``verdicts``: the checks of a case's expectations and the verdict's reasons, from the numbers;
- ``report``: its report text and PNG figures (matplotlib); ``web``: its interactive figures in report.html.

``optim.stages.variants``, ``optim.stages.variants_report`` and ``optim.stages.verdicts`` re-export them
under their former names.
"""
