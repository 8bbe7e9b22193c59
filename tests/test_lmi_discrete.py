"""Tests of the discrete-time H-inf synthesis (gantry.synthesis.lmi_discrete) and the discrete H-inf norm.

References: SLICOT SB10DD (the discrete-time Riccati (Glover-Doyle type) H-inf controller), bisected on gamma
with an independent closed-loop check; a dense frequency sweep of sigma_max(G(e^{j theta})); the bilinear map's
defining identity G_c(j tan(theta/2)) = G_d(e^{j theta}).
"""

from __future__ import annotations

import numpy as np
import pytest

from gantry.analysis.norms import bilinear_to_continuous, hinf_norm_discrete
from gantry.controllers.discretize import zoh_matrices
from gantry.errors import StabilizabilityError
from gantry.synthesis.lmi_discrete import check_discrete_controller, hinf_lmi_discrete
from gantry.systems.plant import GeneralizedPlant

T = 0.2


def _regular_discrete_plant() -> GeneralizedPlant:
    """ZOH (T = 0.2 s) of a two-mass spring system with force disturbance and sensor noise: D12 and D21 of full
    rank (a regular problem, so the Riccati method applies)."""
    A = np.array([[0, 1, 0, 0], [-2, -0.2, 2, 0.1], [0, 0, 0, 1], [1, 0.05, -1, -0.05]], dtype=float)
    B1 = np.array([[0, 0], [1, 0], [0, 0], [0, 0]], dtype=float)
    B2 = np.array([[0], [0], [0], [1]], dtype=float)
    C1 = np.array([[1, 0, 0, 0], [0, 0, 0, 0]], dtype=float)
    Ad, Bd = zoh_matrices(A, np.hstack([B1, B2]), T)
    return GeneralizedPlant.from_matrices(A=Ad, B1=Bd[:, :2], B2=Bd[:, 2:], C1=C1, C2=np.array([[0, 0, 1.0, 0]]),
                                          D12=np.array([[0], [0.1]]), D21=np.array([[0, 0.1]]), name="two-mass-zoh")


def _sb10dd_optimum(P: GeneralizedPlant) -> float:
    """Smallest gamma for which SB10DD returns a controller that passes the closed-loop check (bisection)."""
    import slycot

    A, B, C, D = P.packed()

    def achieved(g: float) -> bool:
        try:
            out = slycot.sb10dd(P.n, P.nw + P.nu, P.nz + P.ny, P.nu, P.ny, g, A, B, C, D)
        except Exception:  # noqa: BLE001 - SLICOT reports an inadmissible gamma by an exception
            return False
        return check_discrete_controller(P, out[1:5], gamma=g, tol=1e-6).passed

    lo, hi = 1e-3, 1e3
    assert achieved(hi)
    for _ in range(60):
        mid = np.sqrt(lo * hi)
        lo, hi = (lo, mid) if achieved(mid) else (mid, hi)
    return hi


def test_discrete_lmi_optimum_matches_the_discrete_riccati_optimum():
    P = _regular_discrete_plant()
    ref = _sb10dd_optimum(P)                      # 0.8457 for this plant
    res = hinf_lmi_discrete(P, T=T)
    assert res.gamma_opt == pytest.approx(ref, rel=0.01)
    # the returned controller is verified: stable, discrete norm <= (1 + 2 %) gamma, gamma = 1.01 gamma_opt
    assert res.verification.passed and res.verification.spectral_radius < 1.0
    assert res.verified_norm <= 1.02 * res.gamma
    assert res.gamma == pytest.approx(1.01 * res.gamma_opt, rel=1e-9)
    assert res.controller.dt == T and res.method == "lmi_discrete"
    # no controller beats the Riccati optimum: the verified norm is not below it
    assert res.verified_norm >= ref * (1 - 1e-4)


def test_discrete_norm_matches_a_dense_frequency_sweep():
    rng = np.random.default_rng(0)
    A = rng.standard_normal((5, 5))
    A = 0.9 * A / np.max(np.abs(np.linalg.eigvals(A)))
    B, C, D = rng.standard_normal((5, 2)), rng.standard_normal((3, 5)), rng.standard_normal((3, 2))
    norm, theta = hinf_norm_discrete((A, B, C, D))
    sweep = max(np.linalg.norm(C @ np.linalg.solve(np.exp(1j * t) * np.eye(5) - A, B) + D, 2)
                for t in np.linspace(0.0, np.pi, 20001))
    assert sweep <= norm * (1 + 1e-7) and norm == pytest.approx(sweep, rel=1e-5)
    assert 0.0 <= theta <= np.pi
    # the bilinear map: G_c(j tan(theta/2)) = G_d(e^{j theta})
    Ac, Bc, Cc, Dc = bilinear_to_continuous((A, B, C, D))
    for t in (0.3, 2.0):
        Gd = C @ np.linalg.solve(np.exp(1j * t) * np.eye(5) - A, B) + D
        Gc = Cc @ np.linalg.solve(1j * np.tan(t / 2) * np.eye(5) - Ac, Bc) + Dc
        np.testing.assert_allclose(Gc, Gd, rtol=1e-10)
    unstable = np.diag([1.01, 0.5])
    assert hinf_norm_discrete((unstable, np.ones((2, 1)), np.ones((1, 2)), np.zeros((1, 1))))[0] == np.inf


def test_unstabilizable_discrete_plant_is_refused():
    P = _regular_discrete_plant()
    A = np.block([[P.A, np.zeros((4, 1))], [np.zeros((1, 4)), np.array([[1.2]])]])   # an unreachable mode at z = 1.2
    bad = GeneralizedPlant.from_matrices(A=A, B1=np.vstack([P.B1, [[0, 0]]]), B2=np.vstack([P.B2, [[0]]]),
                                         C1=np.hstack([P.C1, [[0], [0]]]), C2=np.hstack([P.C2, [[1.0]]]),
                                         D12=P.D12, D21=P.D21, name="bad")
    with pytest.raises(StabilizabilityError, match="not stabilizable"):
        hinf_lmi_discrete(bad, T=T)
