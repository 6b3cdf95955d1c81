"""Second derivatives of the hand position: ``KinematicModel.fk_hessian`` and ``motionpred.framework.kinematics.dh.hand_hessian``.

References are independent of the code under test: central differences of the
model's own Jacobian (``fk_jacobian``), the hand-derived second derivatives of
a planar arm and of an R-P-P chain, and the finite-difference default of
:class:`KinematicModel` against the exact DH version.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from motionpred.framework.config.loading import load_model
from motionpred.framework.kinematics import dh
from motionpred.framework.model import KinematicModel
from motionpred.plugins.models.dh import DHModel

STEP = 1e-5


def jacobian_differences(model: KinematicModel, q: np.ndarray) -> np.ndarray:
    """(T, 3, n, n): column k is the central difference of fk_jacobian along joint k."""
    hessian = np.empty((q.shape[0], 3, model.dof, model.dof))
    for k in range(model.dof):
        shift = np.zeros(model.dof)
        shift[k] = STEP
        hessian[..., k] = (model.fk_jacobian(q + shift)[1] - model.fk_jacobian(q - shift)[1]) / (2 * STEP)
    return hessian


def table_differences(table: dh.DHTable, q: np.ndarray) -> np.ndarray:
    hessian = np.empty((q.shape[0], 3, table.dof, table.dof))
    for k in range(table.dof):
        shift = np.zeros(table.dof)
        shift[k] = STEP
        hessian[..., k] = (dh.hand_jacobian(table, q + shift)[1] - dh.hand_jacobian(table, q - shift)[1]) / (2 * STEP)
    return hessian


@pytest.fixture(scope="module", params=["santos15", "santos21"])
def human(request):
    return load_model(request.param)


def human_postures(model: KinematicModel, count: int = 6) -> np.ndarray:
    rng = np.random.default_rng(20040601)
    return np.vstack(
        [rng.uniform(model.lower, model.upper, size=(count, model.dof)), model.neutral, np.zeros(model.dof)]
    )


def test_human_hessians_match_differences_of_the_jacobian(human):
    q = human_postures(human)
    hessian = human.fk_hessian(q)
    assert hessian.shape == (len(q), 3, human.dof, human.dof)
    np.testing.assert_allclose(hessian, jacobian_differences(human, q), rtol=0, atol=1e-6)


def test_hessian_is_symmetric_and_single_posture_drops_the_batch_axis(human):
    q = human_postures(human)
    hessian = human.fk_hessian(q)
    np.testing.assert_array_equal(hessian, np.swapaxes(hessian, -1, -2))
    single = human.fk_hessian(q[2])
    assert single.shape == (3, human.dof, human.dof)
    np.testing.assert_allclose(single, hessian[2], rtol=0, atol=1e-12)


def test_weights_give_the_contracted_hessian(human):
    q = human_postures(human)
    rng = np.random.default_rng(3)
    weights = rng.normal(size=(len(q), 3))
    expected = np.einsum("ta,taij->tij", weights, human.fk_hessian(q))
    np.testing.assert_allclose(human.fk_hessian(q, weights), expected, rtol=0, atol=1e-10)
    np.testing.assert_allclose(human.fk_hessian(q[1], weights[1]), expected[1], rtol=0, atol=1e-10)
    with pytest.raises(ValueError, match="weights"):
        human.fk_hessian(q, weights[:2])


def test_squared_distance_hessian_is_two_jtj_plus_the_contraction(human):
    """The use it is for: d2/dq2 ||x - p||^2 = 2 J^T J + sum_a 2 (x - p)_a H_a, against differences of its gradient."""
    q = human.neutral + 0.1
    target = human.fk(q) + np.array([3.0, -2.0, 1.0])

    def gradient(posture: np.ndarray) -> np.ndarray:
        x, jac = human.fk_jacobian(posture)
        return 2.0 * (x - target) @ jac

    x, jac = human.fk_jacobian(q)
    exact = 2.0 * jac.T @ jac + human.fk_hessian(q, 2.0 * (x - target))
    numeric = np.empty_like(exact)
    for k in range(human.dof):
        shift = np.zeros(human.dof)
        shift[k] = STEP
        numeric[:, k] = (gradient(q + shift) - gradient(q - shift)) / (2 * STEP)
    np.testing.assert_allclose(exact, numeric, rtol=0, atol=1e-5)


def test_torch_backend_model_gives_the_same_hessian():
    numpy_model = load_model("santos21")
    torch_model = load_model("santos21", backend="pytorch_kinematics")
    q = human_postures(numpy_model, 3)
    np.testing.assert_allclose(torch_model.fk_hessian(q), numpy_model.fk_hessian(q), rtol=0, atol=1e-9)


# ------------------------------------------------------------------ hand-derived references

L1, L2, L3 = 30.0, 25.0, 10.0


def test_planar_arm_hessian_matches_hand_derived():
    """x = L1 c1 + R c12, y = L1 s1 + R s12 (R = L2 + L3): second derivatives by hand."""
    joints = [
        {"name": "shoulder", "type": "revolute", "a": L1, "lower": -180, "upper": 180},
        {"name": "elbow", "type": "revolute", "a": L2, "lower": -180, "upper": 180},
    ]
    arm = DHModel(label="planar2", joints=joints, tool=[L3, 0.0, 0.0])
    reach = L2 + L3
    for q1, q2 in np.radians([[0.0, 0.0], [30.0, 45.0], [-60.0, 120.0], [170.0, -35.0]]):
        c1, s1, c12, s12 = math.cos(q1), math.sin(q1), math.cos(q1 + q2), math.sin(q1 + q2)
        expected = np.zeros((3, 2, 2))
        expected[0] = [[-L1 * c1 - reach * c12, -reach * c12], [-reach * c12, -reach * c12]]
        expected[1] = [[-L1 * s1 - reach * s12, -reach * s12], [-reach * s12, -reach * s12]]
        np.testing.assert_allclose(arm.fk_hessian([q1, q2]), expected, rtol=0, atol=1e-12)


H_CYL, T_CYL = 40.0, 5.0


def test_prismatic_chain_hessian_matches_hand_derived():
    """R-P-P: x = (-(q3 + T) sin q1, (q3 + T) cos q1, H + q2); only d2/dq1^2 and d2/dq1 dq3 are non-zero."""
    table = dh.DHTable(
        theta=np.zeros(3),
        d=np.array([H_CYL, 0.0, 0.0]),
        a=np.zeros(3),
        alpha=np.array([0.0, -math.pi / 2, 0.0]),
        prismatic=np.array([False, True, True]),
        tool=np.array([0.0, 0.0, T_CYL]),
        base=np.eye(4),
    )
    postures = np.array([[0.0, 0.0, 0.0], [math.pi / 2, 3.0, 10.0], [-0.7, -12.0, 22.5]])
    hessian = dh.hand_hessian(table, postures)
    for h, (q1, _, q3) in zip(hessian, postures):
        reach = q3 + T_CYL
        expected = np.zeros((3, 3, 3))
        expected[0, 0, 0], expected[1, 0, 0] = reach * math.sin(q1), -reach * math.cos(q1)
        expected[0, 0, 2] = expected[0, 2, 0] = -math.cos(q1)
        expected[1, 0, 2] = expected[1, 2, 0] = -math.sin(q1)
        np.testing.assert_allclose(h, expected, rtol=0, atol=1e-12)


# ------------------------------------------------------------------ random tables, both code paths


def random_table(seed: int, n: int, generic_alpha: bool) -> dh.DHTable:
    """Lengths of a few to tens of cm, some prismatic joints; alpha a multiple of 90 deg unless generic_alpha."""
    rng = np.random.default_rng(seed)
    prismatic = rng.random(n) < 0.3
    alphas = [0.0, math.pi / 2, -math.pi / 2, math.pi] + ([0.7, -2.1] if generic_alpha else [])
    rotation, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    rotation[:, 0] *= np.sign(np.linalg.det(rotation))
    base = np.eye(4)
    base[:3, :3], base[:3, 3] = rotation, rng.normal(scale=20.0, size=3)
    return dh.DHTable(
        theta=rng.uniform(-math.pi, math.pi, n),
        d=rng.normal(scale=10.0, size=n),
        a=rng.normal(scale=10.0, size=n),
        alpha=rng.choice(alphas, size=n),
        prismatic=prismatic,
        tool=rng.normal(scale=5.0, size=3),
        base=base,
    )


@pytest.mark.parametrize("generic_alpha", [False, True], ids=["axis-aligned", "generic-alpha"])
@pytest.mark.parametrize("seed, n", [(1, 21), (2, 15), (3, 7), (4, 1), (5, 2)])
def test_random_table_hessians_match_differences(seed, n, generic_alpha):
    table = random_table(seed, n, generic_alpha)
    rng = np.random.default_rng(seed)
    q = np.where(table.prismatic, rng.uniform(-10.0, 10.0, (5, n)), rng.uniform(-math.pi, math.pi, (5, n)))
    hessian = dh.hand_hessian(table, q)
    np.testing.assert_allclose(hessian, table_differences(table, q), rtol=0, atol=1e-6)
    # a prismatic joint i changes no column j >= i
    for i in np.flatnonzero(table.prismatic):
        np.testing.assert_allclose(hessian[:, :, i, i:], 0.0, atol=1e-12)
    x, jac, again = dh.hand_derivatives(table, q)
    np.testing.assert_allclose(x, dh.hand_position(table, q), rtol=0, atol=1e-12)
    np.testing.assert_allclose(jac, dh.hand_jacobian(table, q)[1], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(again, hessian)


class _DifferencedModel(KinematicModel):
    """A DH model's kinematics without its exact Hessian: the interface's finite-difference default."""

    def __init__(self, inner: DHModel) -> None:
        self.inner = inner
        for name in ("label", "joint_names", "joint_types", "parts", "lower", "upper", "neutral", "weights", "tool"):
            setattr(self, name, getattr(inner, name))

    @property
    def dh(self):
        return self.inner.dh

    def _hand_positions(self, q):
        return self.inner._hand_positions(q)

    def _hand_jacobians(self, q):
        return self.inner._hand_jacobians(q)

    def _frame_origins(self, q):
        return self.inner._frame_origins(q)


def test_finite_difference_default_matches_the_exact_hessian(human):
    differenced = _DifferencedModel(human)
    q = human_postures(human, 3)
    np.testing.assert_allclose(differenced.fk_hessian(q), human.fk_hessian(q), rtol=0, atol=1e-6)
    weights = np.random.default_rng(4).normal(size=(len(q), 3))
    np.testing.assert_allclose(differenced.fk_hessian(q, weights), human.fk_hessian(q, weights), rtol=0, atol=1e-6)
    assert differenced.fk_hessian(q[0]).shape == (3, human.dof, human.dof)


def test_urdf_model_has_a_hessian():
    model = load_model("urdf_example")
    q = 0.5 * (model.lower + model.upper) + 0.1
    hessian = model.fk_hessian(q)
    assert hessian.shape == (3, model.dof, model.dof)
    np.testing.assert_allclose(hessian, jacobian_differences(model, q[None, :])[0], rtol=0, atol=1e-5)


@pytest.mark.parametrize("backend", ["numpy", "pytorch_kinematics"])
def test_derivatives_are_the_jacobian_and_the_contracted_hessian(backend):
    model = load_model("santos21", backend=backend)
    q = human_postures(model, 3)
    weights = np.random.default_rng(6).normal(size=(len(q), 3))
    x, jac, hessian = model.fk_derivatives(q, weights)
    x_ref, jac_ref = model.fk_jacobian(q)
    np.testing.assert_array_equal(x, x_ref)
    np.testing.assert_array_equal(jac, jac_ref)
    np.testing.assert_array_equal(hessian, model.fk_hessian(q, weights))
    one = model.fk_derivatives(q[0], weights[0])
    assert [part.shape for part in one] == [(3,), (3, model.dof), (model.dof, model.dof)]
    np.testing.assert_array_equal(one[2], model.fk_hessian(q[0], weights[0]))


def test_derivatives_of_the_finite_difference_default(human):
    differenced = _DifferencedModel(human)
    q = human_postures(human, 2)
    weights = np.random.default_rng(7).normal(size=(len(q), 3))
    _, jac, hessian = differenced.fk_derivatives(q, weights)
    np.testing.assert_array_equal(jac, differenced.fk_jacobian(q)[1])
    np.testing.assert_allclose(hessian, human.fk_hessian(q, weights), rtol=0, atol=1e-6)
    with pytest.raises(ValueError, match="weights"):
        human.fk_derivatives(q, weights[0])
