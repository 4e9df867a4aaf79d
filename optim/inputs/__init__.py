"""Reading and bounding what a user gives: the study file, its tyre files, the error every bad input raises."""

__all__: list[str] = []
