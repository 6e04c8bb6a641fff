"""The one-sided log rule: int_0^1 f(x) dx for f = p(x) + q(x) ln x, p and q smooth.

NODES nodes x_i = ((v_i + 1) / 2)^GRADING (v_i the Gauss-Legendre nodes, clustered
at x = 0) with the weights w of least norm that integrate p + q ln x exactly for p, q
the shifted Legendre polynomials of degree < DEGREE:

    int_0^1 P_n = delta_n0,    int_0^1 P_n ln x = -1 (n = 0), (-1)^(n+1) / (n (n + 1)).

The weights are computed in 40-digit arithmetic (:func:`compute_log_rule`, mpmath) and
stored below: the same least-norm problem in double precision (numpy's lstsq) gave
weights off by 3e-6 and integrals off by up to 7e-13, which the thin gap amplifies
(tests/test_bem_quadrature.py regenerates the table and checks it).
Against mpmath's integrals on [0, 1]: 3e-17 or less for p, q with singularities 0.2 ...
0.5 away (24 nodes of degree 12: 8e-15).

A second, cheaper rule (FAR_NODES nodes of degree FAR_DEGREE, X_FAR, WEIGHTS_FAR, the same
construction) serves intervals whose other singularities are far
(:data:`dragkit.bem.quadrature.LOG_FAR`): for ln(x) / (x - y)^2 with y 2 beyond either end
of [0, 1], both rules are exact to rounding (2.2e-16); 0.5 beyond the far end, where the
graded nodes are sparse, this rule is off by 1.5e-11, the 32-node rule by 0 (mpmath's
integrals; tests/test_bem_quadrature.py).
"""

from __future__ import annotations

import numpy as np

__all__ = ["DEGREE", "FAR_DEGREE", "FAR_NODES", "GRADING", "NODES", "WEIGHTS", "WEIGHTS_FAR",
           "X", "X_FAR", "compute_log_rule"]

NODES = 32  # nodes of the rule
DEGREE = 16  # exact for p + q ln x with deg p, q < DEGREE
GRADING = 2  # x = v^GRADING, v in (0, 1) the Gauss-Legendre nodes
FAR_NODES = 20  # the far rule's nodes ...
FAR_DEGREE = 10  # ... and degree (the same GRADING)


def compute_log_rule(nodes: int = NODES, degree: int = DEGREE, grading: int = GRADING,
                     digits: int = 40) -> tuple[list, list]:
    """The rule's nodes and weights in ``digits``-digit arithmetic (needs mpmath)."""
    import mpmath as mp

    with mp.workdps(digits):
        gauss = np.polynomial.legendre.leggauss(nodes)[0]
        v = [mp.findroot(lambda t: mp.legendre(nodes, t), mp.mpf(g)) for g in gauss]
        x = [((t + 1) / 2) ** grading for t in v]
        rows = [[mp.legendre(n, 2 * xi - 1) for xi in x] for n in range(degree)]
        rows += [[mp.legendre(n, 2 * xi - 1) * mp.log(xi) for xi in x] for n in range(degree)]
        A = mp.matrix(rows)
        moments = [mp.mpf(1)] + [mp.mpf(0)] * (degree - 1) + [mp.mpf(-1)] + [
            mp.mpf((-1) ** (n + 1)) / (n * (n + 1)) for n in range(1, degree)]
        weights = A.T * mp.lu_solve(A * A.T, mp.matrix(moments))  # least norm
        return x, [weights[i] for i in range(nodes)]


# the stored rule (compute_log_rule(), rounded to double)
X = np.array([
    1.8716129946806125e-06,
    5.17571500029866e-05,
    0.00031042465782005543,
    0.001059304737455828,
    0.0026873256854218065,
    0.005672528948155061,
    0.010559227529936582,
    0.017931604380610075,
    0.028384791512149017,
    0.042494574206889506,
    0.06078692495276092,
    0.08370858640891106,
    0.11159989115410943,
    0.14467092930732783,
    0.182982056129497,
    0.22642957479718043,
    0.2747372404849187,
    0.3274540177122935,
    0.3839582915594649,
    0.44346849343623707,
    0.5050598625395464,
    0.5676868338849903,
    0.6302103314476518,
    0.6914290584423642,
    0.7501137231208997,
    0.805043023497879,
    0.855040142680725,
    0.8990084814514739,
    0.9359653806751955,
    0.9650726802453264,
    0.9856632686952713,
    0.9972657334624763,
])
WEIGHTS = np.array([
    9.121676821191704e-06,
    0.00011828288938360041,
    0.0004457399195896444,
    0.0011175121344386236,
    0.00221828203517673,
    0.003843544375525932,
    0.0060274867356303295,
    0.008817132070010824,
    0.012185597305170185,
    0.01612219245162425,
    0.020537403291107554,
    0.025363011220133395,
    0.030455014983696956,
    0.03569724646435032,
    0.0409080143825075,
    0.04594084626056912,
    0.0505994355676675,
    0.05473013226443001,
    0.058148086894443,
    0.06071759986825501,
    0.06229063317929035,
    0.06277273296205915,
    0.062073670188543255,
    0.06015811294248738,
    0.05700722816493671,
    0.05265447833345013,
    0.04715657372689246,
    0.04061568561175257,
    0.03315809157929122,
    0.024944848678288542,
    0.016157230305918827,
    0.007009031536557722,
])

# the far rule (compute_log_rule(FAR_NODES, FAR_DEGREE), rounded to double)
X_FAR = np.array([
    1.1804037289769533e-05,
    0.0003245055060169831,
    0.0019256988960929151,
    0.006470837188913183,
    0.01608687542003542,
    0.03311423082817937,
    0.05981277244514305,
    0.09806101582803448,
    0.1490786729242584,
    0.21320081654245024,
    0.28972733767594755,
    0.3768645240659035,
    0.47176710454345405,
    0.5706797743959702,
    0.6691679115546944,
    0.7624187818801862,
    0.845587809011132,
    0.9141601271474188,
    0.9642964327839307,
    0.9931404032223847,
])
WEIGHTS_FAR = np.array([
    5.750344376212014e-05,
    0.0007388151627289081,
    0.0027403909434304827,
    0.00671045261448871,
    0.012915527055568048,
    0.021521595803924477,
    0.032192978505877705,
    0.04451055200314449,
    0.05758353422292754,
    0.07054440630721164,
    0.08220987896342134,
    0.09158679730864211,
    0.09758985013531393,
    0.09948992943300514,
    0.09667981843235464,
    0.08900694064699015,
    0.07657421001013379,
    0.059924148186651933,
    0.03986883514102913,
    0.017553835679393733,
])
