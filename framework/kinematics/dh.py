"""Standard Denavit-Hartenberg kinematics, vectorized over a batch of postures (numpy).

Row i of a table gives the transform from frame i-1 to frame i,
``A_i = Rot_z(theta_i) Trans_z(d_i) Trans_x(a_i) Rot_x(alpha_i)``, where the
joint variable q_i adds to ``theta_i`` (revolute) or to ``d_i`` (prismatic).
Frame 0 is the base frame; joint i moves about or along the z axis of frame i-1.
Lengths are in centimetres, angles in radians.

How the hand functions are computed
-----------------------------------
Numpy pays about a microsecond per call whatever the (small) array size, so
:func:`hand_position`, :func:`hand_jacobian`, :func:`hand_hessian` and
:func:`frame_origins` arrange the chain to need one array operation per joint:

* Only the orientations are chained: ``R_k = R_{k-1} Rot_z(phi_k) Rot_x(alpha_k)``
  with ``phi_k = theta_k + q_k`` (revolute) or ``theta_k`` (prismatic). The
  origins need no chain: ``Rot_z`` commutes with ``Trans_z``, so
  ``o_k - o_{k-1} = R_k u_k`` with the constant ``u_k = (a_k, d_k sin alpha_k,
  d_k cos alpha_k)``, plus ``q_k z_{k-1}`` for a prismatic joint.
* ``Rot_z(phi)`` turns the first two columns of ``R_{k-1}``:
  ``x' + i y' = e^{-i phi} (x + i y)``. The columns are kept as "slots" of
  one buffer, each slot holding one world axis for every posture, and two
  neighbouring slots read as one complex number; the turn is then one complex
  multiplication. ``Rot_x`` by a multiple of 90 degrees only renames
  and negates columns: a *plan*, made once per table and cached, places every
  product in the slots so that the next joint's two columns are again
  neighbours (reading them the other way round where ``Rot_x`` brings the old
  z column in) and folds the signs into the angles. A table with some other
  ``alpha`` uses the plain 4x4 chain (:func:`frame_poses`).
* cos and sin come from one ``tan`` of the half angle (numpy's float64 ``tan``
  is vectorized, its ``cos`` and ``sin`` are not).
* The hand point, every ``x - o_{k-1}`` and the origins are then one gather of
  slots and one matrix product with a constant matrix of the table; the
  Jacobian is one cross product, ``J_k = z_{k-1} x (x - o_{k-1})``, three
  operations on rows x, y, z, x, y (the first two repeated) shifted by one
  (``z_{k-1}`` for prismatic joints), and the Hessian one more,
  ``d2x / dq_i dq_j = z_{i-1} x J_j`` for i <= j (zero for prismatic i).

Results are always new arrays (hand points, Jacobians and origins as
transposed views of them: they are not C-contiguous); the work buffers, kept
per table, batch size and thread, are reused between calls.
"""

from __future__ import annotations

import threading
import weakref
from dataclasses import dataclass

import numpy as np

REVOLUTE = "revolute"
PRISMATIC = "prismatic"
JOINT_TYPES = (REVOLUTE, PRISMATIC)

#: |sin alpha| or |cos alpha| below this counts as zero: alpha is then a multiple of 90 degrees.
_AXIS_ALIGNED = 1e-14
#: Work buffers kept per plan and thread (distinct batch sizes).
_WORKSPACES_KEPT = 8


@dataclass(frozen=True)
class DHTable:
    """A serial chain in standard DH form.

    The arrays must not be changed in place once the table is used: the
    constant parts of its kinematics are computed on first use and cached.

    Attributes
    ----------
    theta, d, a, alpha : ndarray, shape (n,)
        The DH parameters; ``theta`` and ``d`` are the offsets at q = 0
        (radians and cm), ``a`` in cm, ``alpha`` in radians.
    prismatic : ndarray of bool, shape (n,)
        True where the joint is prismatic (q in cm), False where revolute (q in rad).
    tool : ndarray, shape (3,)
        The end-effector point in the last frame, cm.
    base : ndarray, shape (4, 4)
        The pose of frame 0 in the world (base) frame.
    """

    theta: np.ndarray
    d: np.ndarray
    a: np.ndarray
    alpha: np.ndarray
    prismatic: np.ndarray
    tool: np.ndarray
    base: np.ndarray

    @property
    def dof(self) -> int:
        return int(self.theta.shape[0])


# ------------------------------------------------------------------ the plain 4x4 chain


def link_transforms(table: DHTable, q: np.ndarray) -> np.ndarray:
    """The transforms of every joint for a batch of postures.

    Parameters
    ----------
    table : DHTable
    q : ndarray, shape (T, n)
        Joint values (rad for revolute, cm for prismatic joints).

    Returns
    -------
    ndarray, shape (T, n, 4, 4)
        ``A[t, i]`` maps frame i+1 coordinates to frame i coordinates.
    """
    theta = table.theta + np.where(table.prismatic, 0.0, q)
    d = table.d + np.where(table.prismatic, q, 0.0)
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(table.alpha), np.sin(table.alpha)
    out = np.zeros(q.shape + (4, 4))
    out[..., 0, 0] = ct
    out[..., 0, 1] = -st * ca
    out[..., 0, 2] = st * sa
    out[..., 0, 3] = table.a * ct
    out[..., 1, 0] = st
    out[..., 1, 1] = ct * ca
    out[..., 1, 2] = -ct * sa
    out[..., 1, 3] = table.a * st
    out[..., 2, 1] = sa
    out[..., 2, 2] = ca
    out[..., 2, 3] = d
    out[..., 3, 3] = 1.0
    return out


def frame_poses(table: DHTable, q: np.ndarray) -> np.ndarray:
    """World poses of frames 0..n for a batch of postures.

    Parameters
    ----------
    q : ndarray, shape (T, n)

    Returns
    -------
    ndarray, shape (T, n+1, 4, 4)
        Pose of frame k in the world frame; index 0 is the base.
    """
    links = link_transforms(table, q)
    poses = np.empty((q.shape[0], table.dof + 1, 4, 4))
    poses[:, 0] = table.base
    for i in range(table.dof):
        np.matmul(poses[:, i], links[:, i], out=poses[:, i + 1])
    return poses


def _poses_hand_jacobian(table: DHTable, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hand (T, 3), Jacobian (T, 3, n) and joint axes (T, n, 3) from :func:`frame_poses`."""
    poses = frame_poses(table, q)
    last = poses[:, -1]
    x = last[:, :3, :3] @ table.tool + last[:, :3, 3]
    axes = poses[:, :-1, :3, 2]
    origins = poses[:, :-1, :3, 3]
    columns = np.where(table.prismatic[None, :, None], axes, np.cross(axes, x[:, None, :] - origins))
    return x, np.swapaxes(columns, 1, 2), axes


# ------------------------------------------------------------------ the plan of a table


class _Plan:
    """The constant part of a table's kinematics: where each column lives, the gather and sum matrices.

    A role ``(slot, sign)`` says that a frame's column is ``sign`` times the
    slot's content. Joint k reads the complex number ``slot(x) + i slot(x)+1``
    (the second slot holds ``sign_y * y``) and writes two new slots: in natural
    order ``(x', sign_y y')`` when ``Rot_x`` keeps x-y (alpha 0 or 180), or in
    reverse order ``(-sign_y y', x')`` just below the slot of z when alpha is
    +-90 (so that x' and the old z, the next y, are neighbours). Both are
    ``e^{-i psi} (x + i sign_y y)`` with ``psi = sign_y phi`` (natural) or
    ``sign_y phi - pi/2`` (reverse).
    """

    def __init__(self, table: DHTable) -> None:
        n = table.dof
        alpha = np.asarray(table.alpha, dtype=float)
        ca, sa = np.cos(alpha), np.sin(alpha)
        self.fast = bool(n) and bool(np.all((np.abs(sa) < _AXIS_ALIGNED) | (np.abs(ca) < _AXIS_ALIGNED)))
        self._local = threading.local()
        if not self.fast:
            return
        theta = np.asarray(table.theta, dtype=float)
        d = np.asarray(table.d, dtype=float)
        a = np.asarray(table.a, dtype=float)
        prismatic = np.asarray(table.prismatic, dtype=bool)
        tool = np.asarray(table.tool, dtype=float)
        base = np.asarray(table.base, dtype=float)
        self.n = n
        self.revolute = ~prismatic
        self.prismatic_index = np.flatnonzero(prismatic)
        self.base_origin = base[:3, 3].copy()
        # Positions on an open line: natural pairs go up from 0, reverse pairs go down below the base z.
        up, z_position = 2, -1
        x, y, z = (0, 1.0), (1, 1.0), (z_position, 1.0)
        written: dict[int, tuple[str, int]] = {0: ("base", 0), 1: ("base", 1), z_position: ("base", 2)}
        reads, writes, psi_offset, psi_scale = [], [], np.empty(n), np.empty(n)
        frames = [(x, y, z)]
        for k in range(n):
            if y[0] != x[0] + 1 or x[1] != 1.0:  # pragma: no cover - the placement guarantees it
                raise AssertionError("DH plan: the x and y columns are not neighbours")
            sign_y = y[1]
            reads.append(x[0])
            quarter = abs(ca[k]) < _AXIS_ALIGNED
            if quarter:  # reverse pair below z: (-sign_y y', x')
                out = z[0] - 2
                new_x, new_y = (out + 1, 1.0), (out, -sign_y)
                offset = -0.5 * np.pi
            else:
                out = up
                up += 2
                new_x, new_y = (out, 1.0), (out + 1, sign_y)
                offset = 0.0
            for slot in (out, out + 1):
                if slot in written:  # pragma: no cover - the placement guarantees it
                    raise AssertionError("DH plan: a slot is written twice")
                written[slot] = ("joint", k)
            writes.append(out)
            psi_scale[k] = 0.0 if prismatic[k] else sign_y
            psi_offset[k] = sign_y * theta[k] + offset
            if quarter:
                if sa[k] > 0:  # Rot_x(90): y'' = z', z'' = -y'
                    y, z = z, (new_y[0], -new_y[1])
                else:  # Rot_x(-90): y'' = -z', z'' = y'
                    y, z = (z[0], -z[1]), new_y
                x = new_x
            elif ca[k] > 0:  # Rot_x(0)
                x, y = new_x, new_y
            else:  # Rot_x(180): y'' = -y', z'' = -z'
                x, y, z = new_x, (new_y[0], -new_y[1]), (z[0], -z[1])
            frames.append((x, y, z))
        low = min(written)
        self.slots = max(written) - low + 1
        shift = -low

        def role(r: tuple[int, float]) -> tuple[int, float]:
            return r[0] + shift, r[1]

        self.frames = [tuple(role(r) for r in frame) for frame in frames]
        self.reads = np.array(reads) + shift
        self.writes = np.array(writes) + shift
        self.base_slots = (shift, shift + 1, z_position + shift)
        self.base_columns = base[:3, :3]
        # half angles psi / 2 = (scale q + offset) / 2
        self.half_scale = (0.5 * psi_scale)[:, None]
        self.half_offset = (0.5 * psi_offset)[:, None]
        # offsets W_k = R_k u_k, the tool R_n tool, and q_k z_{k-1} for prismatic joints, as gathered slots
        u = np.stack([a, d * sa, d * ca], axis=1)
        gather, coef, owner, is_tool = [], [], [], []
        for k in range(n):
            for j in range(3):
                if u[k, j] != 0.0:
                    slot, sign = self.frames[k + 1][j]
                    gather.append(slot), coef.append(sign * u[k, j]), owner.append(k), is_tool.append(False)
        for j in range(3):
            if tool[j] != 0.0:
                slot, sign = self.frames[n][j]
                gather.append(slot), coef.append(sign * tool[j]), owner.append(n - 1), is_tool.append(True)
        self.n_fixed = len(gather)
        for k in self.prismatic_index:
            slot, sign = self.frames[k][2]
            gather.append(slot), coef.append(sign), owner.append(k), is_tool.append(False)
        # the base origin, a constant slot after the spare one: in the hand and every origin, not in x - o_k
        self.origin_slot = self.slots + 1
        gather.append(self.origin_slot), coef.append(1.0), owner.append(-1), is_tool.append(False)
        self.gather = np.array(gather, dtype=np.intp)
        coef, owner, is_tool = np.array(coef), np.array(owner), np.array(is_tool)
        # D_k = sign(z_{k-1}) (x - o_{k-1}): the offsets of joints k..n and the tool, for k = 1..n
        self.z_slot = np.array([self.frames[k][2][0] for k in range(n)], dtype=np.intp)
        self.z_sign = np.array([self.frames[k][2][1] for k in range(n)])
        joints = np.arange(n)
        self.hand_sums_t = np.ascontiguousarray(
            ((owner[None, :] >= joints[:, None]) * coef[None, :] * self.z_sign[:, None]).T
        )
        self.hand_t = coef.copy()  # the hand: o_0, every offset and the tool
        # origins of frames 0..n: o_0 and the offsets of joints 1..k
        frames_index = np.arange(n + 1)
        self.origin_sums_t = np.ascontiguousarray(
            ((owner[None, :] < frames_index[:, None]) * (~is_tool)[None, :] * coef[None, :]).T
        )
        self.prismatic_z_sign = self.z_sign[self.prismatic_index]
        self.hessian_z_scale = self.z_sign * self.revolute
        lower = np.tril_indices(n, -1)
        self.lower_flat = lower[0] * n + lower[1]
        self.lower_mirror = lower[1] * n + lower[0]

    def workspace(self, count: int) -> "_Workspace":
        """The work buffers for a batch of ``count`` postures (this thread's)."""
        cache = getattr(self._local, "cache", None)
        if cache is None:
            cache = self._local.cache = {}
        space = cache.get(count)
        if space is None:
            if len(cache) >= _WORKSPACES_KEPT:
                cache.pop(next(iter(cache)))
            space = cache[count] = _Workspace(self, count)
        return space


class _Workspace:
    """Preallocated buffers and views for one plan and batch size T.

    ``slots`` is (3 T, S): row ``r T + t`` holds world row r (x, y, z) at
    posture t, column s is slot s; two neighbouring columns read as one
    complex column. ``gathered``, ``sums`` and ``z`` have 5 T rows (x, y, z,
    x, y): the chain fills the first 3 T, :func:`_repeat_rows` the rest.
    """

    def __init__(self, plan: _Plan, count: int) -> None:
        n = plan.n
        rows = 3 * count
        # one spare column so that every pair view fits, then the base origin (a constant "slot")
        self.slots = np.zeros((rows, plan.slots + 2))
        for column, slot in enumerate(plan.base_slots):
            self.slots[:, slot] = np.repeat(plan.base_columns[:, column], count)
        self.slots[:, plan.origin_slot] = np.repeat(plan.base_origin, count)
        self.half = np.empty((n, count))
        self.tangent_pair = np.ones((n, count), dtype=complex)  # 1 + i tan(psi/2)
        self.tangent_imag = self.tangent_pair.imag
        self.turn_once = np.empty((n, count), dtype=complex)
        self.turn = np.empty((n, 3, count), dtype=complex)  # e^{-i psi}, repeated for the 3 rows
        self.steps = [
            (_pair(self.slots, read), self.turn[k].reshape(rows), _pair(self.slots, write))
            for k, (read, write) in enumerate(zip(plan.reads, plan.writes))
        ]
        self.gathered = np.empty((5 * count, plan.gather.shape[0]))
        self.gathered_head = self.gathered[:rows]
        stop = plan.n_fixed + plan.prismatic_index.size
        self.gathered_prismatic = self.gathered_head.reshape(3, count, -1)[:, :, plan.n_fixed : stop]
        self.sums = np.empty((5 * count, n))
        self.z = np.empty((5 * count, n))
        self.cross_temp = np.empty((3, count, n))
        # rows x, y, z, then x, y again; views for the cross product z x sums by shifted rows
        for name, array in (("sums", self.sums), ("z", self.z)):
            setattr(self, f"{name}_head", array[:rows])
            setattr(self, f"{name}_tail", array[rows:])
            setattr(self, f"{name}_repeated", array[: 2 * count])
            five = array.reshape(5, count, n)
            setattr(self, f"{name}_1", five[1:4])
            setattr(self, f"{name}_2", five[2:5])
        self.signed_z = np.empty((10, count, n))
        self.columns = np.empty((5, count, n))
        self.columns_head = self.columns[:3]
        self.columns_tail = self.columns[3:]
        self.columns_repeated = self.columns[:2]
        step = self.signed_z.itemsize
        block = count * n * step
        strided = np.lib.stride_tricks.as_strided
        # (T, 3, n, 2): (-z[a+2], z[a+1]) and (T, 3, 2, n): (J[a+1], J[a+2]), for the Hessian's products
        self.hessian_left = strided(
            self.signed_z[2:], (count, 3, n, 2), (n * step, block, step, 4 * block), writeable=False
        )
        self.hessian_right = strided(
            self.columns[1:], (count, 3, 2, n), (n * step, block, block, step), writeable=False
        )


def _pair(slots: np.ndarray, first: int) -> np.ndarray:
    """Columns ``first`` and ``first + 1`` of ``slots`` as one complex column, shape (rows,)."""
    return slots[:, first : first + 2].view(complex)[:, 0]


_PLANS: dict[int, tuple[weakref.ref, _Plan]] = {}


def _plan(table: DHTable) -> _Plan:
    """The table's plan, made on first use and kept while the table lives."""
    key = id(table)
    entry = _PLANS.get(key)
    if entry is not None and entry[0]() is table:
        return entry[1]
    plan = _Plan(table)
    _PLANS[key] = (weakref.ref(table, lambda _, key=key: _PLANS.pop(key, None)), plan)
    return plan


def _chain(plan: _Plan, q: np.ndarray) -> _Workspace:
    """Fill the slots (every frame's axes) and gather the offset columns (3 T rows), for postures ``q`` (T, n)."""
    space = plan.workspace(q.shape[0])
    multiply = np.multiply
    half, turn = space.half, space.turn_once
    multiply(q.T, plan.half_scale, half)
    np.add(half, plan.half_offset, half)
    np.tan(half, space.tangent_imag)  # u = tan(psi/2): e^{-i psi} = (1 - i u) / (1 + i u) = 2 / (1 + i u) - 1
    np.divide(2.0, space.tangent_pair, turn)
    np.subtract(turn[:, None, :], 1.0, space.turn)
    for source, factor, out in space.steps:
        multiply(source, factor, out)
    np.take(space.slots, plan.gather, 1, space.gathered_head, "clip")
    if plan.prismatic_index.size:
        prismatic = space.gathered_prismatic
        multiply(prismatic, q[:, plan.prismatic_index], prismatic)
    return space


def _jacobian_columns(plan: _Plan, q: np.ndarray, out: np.ndarray) -> tuple[np.ndarray, _Workspace]:
    """Hand (T, 3) (a transposed view); the Jacobian written into ``out`` (3, T, n); joint axes in ``space.z``."""
    space = _chain(plan, q)
    copyto, multiply = np.copyto, np.multiply
    np.matmul(space.gathered_head, plan.hand_sums_t, space.sums_head)
    copyto(space.sums_tail, space.sums_repeated)
    hand = (space.gathered_head @ plan.hand_t).reshape(3, q.shape[0]).T
    np.take(space.slots, plan.z_slot, 1, space.z_head, "clip")
    copyto(space.z_tail, space.z_repeated)
    multiply(space.z_1, space.sums_2, out)
    multiply(space.z_2, space.sums_1, space.cross_temp)
    np.subtract(out, space.cross_temp, out)
    if plan.prismatic_index.size:
        z = space.z.reshape(5, q.shape[0], plan.n)
        out[:, :, plan.prismatic_index] = z[:3, :, plan.prismatic_index] * plan.prismatic_z_sign
    return hand, space


# ------------------------------------------------------------------ the public functions


def hand_position(table: DHTable, q: np.ndarray) -> np.ndarray:
    """The tool point in the world frame, shape (T, 3) cm, for ``q`` of shape (T, n)."""
    q = np.asarray(q, dtype=float)
    plan = _plan(table)
    if not plan.fast:
        last = frame_poses(table, q)[:, -1]
        return last[:, :3, :3] @ table.tool + last[:, :3, 3]
    space = _chain(plan, q)
    return (space.gathered_head @ plan.hand_t).reshape(3, q.shape[0]).T


def hand_jacobian(table: DHTable, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Tool point and its position Jacobian for a batch of postures.

    Parameters
    ----------
    q : ndarray, shape (T, n)

    Returns
    -------
    x : ndarray, shape (T, 3)
        Tool point, cm.
    jac : ndarray, shape (T, 3, n)
        ``d x / d q``: cm/rad for revolute columns, cm/cm for prismatic ones.
    """
    q = np.asarray(q, dtype=float)
    plan = _plan(table)
    if not plan.fast:
        x, jac, _ = _poses_hand_jacobian(table, q)
        return x, jac
    columns = np.empty((3, q.shape[0], plan.n))
    hand, _ = _jacobian_columns(plan, q, columns)
    return hand, columns.transpose(1, 0, 2)


def hand_hessian(table: DHTable, q: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
    """Second derivatives of the tool point, ``d2 x / dq_i dq_j``, for a batch of postures.

    For i <= j, ``d2x/dq_i dq_j = z_{i-1} x J_j`` when joint i is revolute (it
    turns column j about its own axis, ``z_{i-1}``) and 0 when it is prismatic
    (a translation changes no column); ``J_j`` is column j of the Jacobian
    (``z_{j-1} x (x - o_{j-1})``, or ``z_{j-1}`` for a prismatic joint). The
    matrix is symmetric.

    Parameters
    ----------
    q : ndarray, shape (T, n)
    weights : ndarray, shape (T, 3), optional
        When given, the Hessians contracted with them, ``sum_a w_ta d2 x_a / dq_i dq_j``
        (for example ``w = 2 (x - p)`` for the Hessian of ``||x - p||^2`` less its
        ``2 J^T J`` part), computed without forming the (T, 3, n, n) array.

    Returns
    -------
    ndarray, shape (T, 3, n, n), or (T, n, n) with ``weights``
        ``H[t, a, i, j] = d2 x_a / dq_i dq_j``: cm/rad^2, cm/(rad cm) or 0 (per cm^2).
    """
    return hand_derivatives(table, q, weights)[2]


def hand_derivatives(
    table: DHTable, q: np.ndarray, weights: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tool point (T, 3), Jacobian (T, 3, n) and Hessian of :func:`hand_hessian`, from one pass of the chain."""
    q = np.asarray(q, dtype=float)
    plan = _plan(table)
    count, n = q.shape[0], table.dof
    if weights is not None:
        weights = np.asarray(weights, dtype=float)
        if weights.shape != (count, 3):
            raise ValueError(f"weights must have shape (T, 3) = {(count, 3)}; got {weights.shape}")
    if not plan.fast:
        hand, jac, axes = _poses_hand_jacobian(table, q)
        axes = axes * (~np.asarray(table.prismatic, dtype=bool))[None, :, None]
        full = np.cross(axes[:, :, None, :], np.swapaxes(jac, 1, 2)[:, None, :, :])  # (T, i, j, 3)
        hessian = np.ascontiguousarray(np.moveaxis(full, 3, 1))
        if weights is not None:
            hessian = np.einsum("ta,taij->tij", weights, hessian)
        lower = np.tril_indices(n, -1)
        hessian[..., lower[0], lower[1]] = hessian[..., lower[1], lower[0]]
        return hand, jac, hessian
    space = plan.workspace(count)
    columns = space.columns  # (5, T, n): the Jacobian's columns, rows x, y, z, x, y
    hand, _ = _jacobian_columns(plan, q, space.columns_head)
    np.copyto(space.columns_tail, space.columns_repeated)
    signed = space.signed_z  # (10, T, n): -z (5 rows), then z (5 rows); zero for prismatic joints
    np.multiply(space.z.reshape(5, count, n), plan.hessian_z_scale, signed[5:])
    np.negative(signed[5:], signed[:5])
    if weights is None:
        # H[t, a] = z[a+1] (x) J[a+2] - z[a+2] (x) J[a+1] (outer products over i, j): for each (t, a)
        # the (n, 2) @ (2, n) product of (-z[a+2], z[a+1]) and (J[a+1], J[a+2]), read as strided views
        hessian = np.matmul(space.hessian_left, space.hessian_right)
        flat = hessian.reshape(count, 3, n * n)
    else:
        # sum_a w_a (z_i x J_j)_a = (w x z_i) . J_j
        w = weights.T[[0, 1, 2, 0, 1], :, None]  # (5, T, 1)
        z = signed[5:]
        turned = np.multiply(w[1:4], z[2:5])
        turned -= w[2:5] * z[1:4]
        hessian = np.matmul(turned.transpose(1, 2, 0), columns[:3].transpose(1, 0, 2))
        flat = hessian.reshape(count, n * n)
    flat[..., plan.lower_flat] = flat[..., plan.lower_mirror]
    jac = columns[:3].transpose(1, 0, 2).copy()  # the buffer is the workspace's
    return hand, jac, hessian


def frame_origins(table: DHTable, q: np.ndarray) -> np.ndarray:
    """Origins of frames 0..n in the world frame, shape (T, n+1, 3) cm, for ``q`` of shape (T, n)."""
    q = np.asarray(q, dtype=float)
    plan = _plan(table)
    if not plan.fast:
        return frame_poses(table, q)[:, :, :3, 3]
    space = _chain(plan, q)
    count = q.shape[0]
    sums = (space.gathered_head @ plan.origin_sums_t).reshape(3, count, plan.n + 1)
    return sums.transpose(1, 2, 0)


def frame_pose(table: DHTable, q: np.ndarray, frame: int) -> tuple[np.ndarray, np.ndarray]:
    """Orientation and origin of one frame in the world frame, for a batch of postures.

    Parameters
    ----------
    q : ndarray, shape (T, n)
    frame : int
        The frame, 0 (the base) to n.

    Returns
    -------
    rotation : ndarray, shape (T, 3, 3)
        Its axes x, y, z as columns.
    origin : ndarray, shape (T, 3)
        cm.
    """
    q = np.asarray(q, dtype=float)
    plan = _plan(table)
    if not plan.fast:
        pose = frame_poses(table, q)[:, frame]
        return pose[:, :3, :3], pose[:, :3, 3]
    space = _chain(plan, q)
    count = q.shape[0]
    slots = space.slots.reshape(3, count, -1)
    rotation = np.stack([sign * slots[:, :, slot] for slot, sign in plan.frames[frame]], axis=2)  # (3, T, 3)
    origin = (space.gathered_head @ plan.origin_sums_t[:, frame]).reshape(3, count)
    return rotation.transpose(1, 0, 2), origin.T


def frame_points(table: DHTable, q: np.ndarray, frames: np.ndarray, local: np.ndarray) -> np.ndarray:
    """World positions of points fixed in frames of the chain, for a batch of postures.

    Parameters
    ----------
    q : ndarray, shape (T, n)
    frames : ndarray of int, shape (P,)
        The frame of each point, 0 (the base) to n.
    local : ndarray, shape (P, 3)
        Each point in its frame, cm.

    Returns
    -------
    ndarray, shape (T, P, 3)
        cm; ``R_f local + o_f`` of each point's frame f, from one pass of the chain (the plain 4x4 chain,
        :func:`frame_poses`, for a table without a plan).
    """
    q = np.asarray(q, dtype=float)
    frames = np.asarray(frames, dtype=np.intp)
    local = np.asarray(local, dtype=float)
    plan = _plan(table)
    if not plan.fast:
        carried = frame_poses(table, q)[:, frames, :3]  # (T, P, 3, 4)
        return (carried[..., :3] @ local[:, :, None])[..., 0] + carried[..., 3]
    space = _chain(plan, q)
    count, points = q.shape[0], frames.shape[0]
    turned = np.zeros((space.slots.shape[1], points))  # the axes' share: slot s times turned[s, p]
    for point, (frame, offset) in enumerate(zip(frames, local)):
        for (slot, sign), length in zip(plan.frames[frame], offset):
            turned[slot, point] += sign * length
    used = np.flatnonzero(np.any(turned, axis=1))
    position = space.gathered_head @ plan.origin_sums_t[:, frames] + space.slots[:, used] @ turned[used]  # (3 T, P)
    return position.reshape(3, count, points).transpose(1, 2, 0)


class NumpyKinematics:
    """The default backend: the vectorized numpy functions of this module bound to one table."""

    def __init__(self, table: DHTable) -> None:
        self.table = table
        self._plan = _plan(table)  # made once, with the model

    def hand_positions(self, q: np.ndarray) -> np.ndarray:
        """(T, n) -> (T, 3) cm."""
        return hand_position(self.table, q)

    def hand_jacobians(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(T, n) -> (T, 3) cm, (T, 3, n)."""
        return hand_jacobian(self.table, q)

    def hand_hessians(self, q: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
        """(T, n) -> (T, 3, n, n): ``d2 x_a / dq_i dq_j``; with ``weights`` (T, 3), (T, n, n) contracted."""
        return hand_hessian(self.table, q, weights)

    def hand_derivatives(self, q: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(T, n), (T, 3) -> hand (T, 3) cm, Jacobian (T, 3, n), Hessian contracted with ``weights`` (T, n, n)."""
        return hand_derivatives(self.table, q, weights)

    def frame_origins(self, q: np.ndarray) -> np.ndarray:
        """(T, n) -> (T, n+1, 3) cm."""
        return frame_origins(self.table, q)
