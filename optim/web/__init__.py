"""Web pages of runs: ``report.html`` per run folder (``optim.web.report``) and an index comparing runs
(``optim.compare``). Built with plotly from a run folder's ``results.json`` and artefacts only."""

__all__: list[str] = []  # nothing re-exported: its modules are private
