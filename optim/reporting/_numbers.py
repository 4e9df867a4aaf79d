"""Numbers in report text that would otherwise print the machine's rounding."""
from __future__ import annotations

ROUNDING = 1e-12  # on a scale of order 1: far above double rounding (about 1e-16 per operation), far below any solver tolerance


def rounding_text(value: float) -> str:
    """A balance's residual on a scale of order 1 (of M g, or rad on unit-norm rows): ``"below 1e-12"`` at rounding level, where its digits are the
    CPU's and its library's (another host's SIMD kernels give others), so a report regenerates byte for byte."""
    return f"below {ROUNDING:.0e}" if abs(value) < ROUNDING else f"{value:.1e}"
