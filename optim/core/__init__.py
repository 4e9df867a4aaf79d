"""The core analysis a run makes before the optional stages: design, evaluation, optimum, tread life."""

__all__: list[str] = []
