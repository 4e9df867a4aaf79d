"""Numbers in report text: a residual at rounding level is said to be one, not printed digit by digit."""
from optim.reporting import rounding_text


def test_a_residual_at_rounding_level_prints_as_below_the_floor_and_a_larger_one_as_itself():
    # the route bound's residual printed 1.4e-15 on one host and 1.2e-15 on another for the same study
    assert rounding_text(1.4e-15) == rounding_text(1.2e-15) == rounding_text(0.0) == rounding_text(-3e-13) == "below 1e-12"
    assert rounding_text(3.2e-9) == "3.2e-09" and rounding_text(1e-12) == "1.0e-12"
    assert rounding_text(float("nan")) == "nan"  # not hidden as small
