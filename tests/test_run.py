"""The time loop's step size: landing on output times without a sliver step."""

from hybrid.run import step_size


def test_step_size_lands_on_the_target():
    eps = 1e-12
    assert step_size(0.0, 0.1, 1.0, eps) == 0.1  # far from the target
    assert step_size(0.0, 0.6, 1.0, eps) == 0.5  # two steps would pass it: halve the rest
    assert step_size(0.9, 0.2, 1.0, eps) == 0.09999999999999998  # the rest, exactly
    assert step_size(0.5, 0.5 - 1e-13, 1.0, eps) == 0.5  # within eps: the rest
