"""The one-sided log rules of the self panels (dragkit.bem.log_rule)."""

import math

import numpy as np
import pytest

from dragkit.bem import log_rule

RULES = {  # name: (nodes, weights, NODES, DEGREE)
    "rule": (log_rule.X, log_rule.WEIGHTS, log_rule.NODES, log_rule.DEGREE),
    "far": (log_rule.X_FAR, log_rule.WEIGHTS_FAR, log_rule.FAR_NODES, log_rule.FAR_DEGREE),
}


@pytest.mark.parametrize("name", RULES)
def test_log_rule_integrates_its_space_exactly(name):
    """p + q ln x, deg p, q < DEGREE: the closed-form moments to rounding (sum |w| = 1)."""
    x, w, nodes, degree = RULES[name]
    assert len(x) == len(w) == nodes
    assert math.isclose(np.abs(w).sum(), 1.0, rel_tol=1e-6)  # no cancelling weights
    P = np.polynomial.legendre.legvander(2.0 * x - 1.0, degree - 1)
    n = np.arange(1, degree)
    smooth = w @ P
    logarithmic = w @ (P * np.log(x)[:, None])
    assert np.allclose(smooth, np.eye(degree)[0], rtol=0, atol=1e-15)
    expected = np.concatenate([[-1.0], (-1.0) ** (n + 1) / (n * (n + 1.0))])
    assert np.allclose(logarithmic, expected, rtol=0, atol=1e-15)


@pytest.mark.parametrize("f, exact", [
    # int_0^1 ln(x) / (x + c)^2 dx = ln(c / (1 + c)) / c (by parts), c = 0.5
    (lambda x: np.log(x) / (x + 0.5) ** 2, 2.0 * math.log(1.0 / 3.0)),
    # int_0^1 e^x ln x dx = -int_0^1 (e^x - 1) / x dx = gamma - Ei(1) (mpmath: -1.3179021514544)
    (lambda x: np.exp(x) * np.log(x), 0.5772156649015329 - 1.8951178163559368),
])
def test_log_rule_beyond_its_space(f, exact):
    """Smooth p, q with singularities 0.5 away: the rule's error is rounding (1e-15)."""
    assert math.isclose(np.dot(log_rule.WEIGHTS, f(log_rule.X)), exact, rel_tol=1e-14)


@pytest.mark.parametrize("c", [2.5, -3.5])
def test_far_log_rule_beyond_its_space(c):
    """Singularities 2.5 beyond either end of [0, 1] (quadrature.LOG_FAR: t's other copies
    3 lengths from the midpoint): the far rule's error is rounding, as the 32-node rule's.

    int_0^1 ln(x) / (x + c)^2 dx = ln(c / (1 + c)) / c (by parts, as above; mpmath agrees).
    """
    exact = math.log(c / (1.0 + c)) / c
    for x, w in ((log_rule.X_FAR, log_rule.WEIGHTS_FAR), (log_rule.X, log_rule.WEIGHTS)):
        assert math.isclose(np.dot(w, np.log(x) / (x + c) ** 2), exact, rel_tol=1e-14)


@pytest.mark.parametrize("name", RULES)
def test_stored_rule_is_the_computed_one(name):
    """The tables below the code are compute_log_rule() (40 digits), rounded to double."""
    pytest.importorskip("mpmath")
    stored_x, stored_w, nodes, degree = RULES[name]
    x, w = log_rule.compute_log_rule(nodes, degree)
    assert np.allclose([float(v) for v in x], stored_x, rtol=1e-15, atol=0)
    assert np.allclose([float(v) for v in w], stored_w, rtol=1e-14, atol=1e-30)
