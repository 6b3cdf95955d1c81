"""DH kinematics on pytorch-kinematics: a DH table turned into a ``pk.SerialChain``.

:func:`dh_to_chain` builds a pytorch-kinematics serial chain from a
:class:`motionpred.framework.kinematics.dh.DHTable`; :class:`TorchKinematics` is the
``backend: pytorch_kinematics`` of the DH model plugin and gives the same three
methods as :class:`motionpred.framework.kinematics.dh.NumpyKinematics`, computed with
pytorch-kinematics' own forward kinematics and Jacobian.

How a DH table maps onto pytorch-kinematics
-------------------------------------------
A standard DH row is ``A_i = Rot_z(theta_i + q_i) Trans_z(d_i) Trans_x(a_i) Rot_x(alpha_i)``
(revolute) or the same with ``d_i + q_i`` (prismatic). Because ``Rot_z`` and
``Trans_z`` commute, ``A_i = J_i(q_i) M_i`` with the joint motion
``J_i = Rot_z(q_i)`` or ``Trans_z(q_i)`` first and the constant
``M_i = Rot_z(theta_i) Trans_z(d_i) Trans_x(a_i) Rot_x(alpha_i)`` after it.
A pytorch-kinematics frame is ``parent @ offset @ J(q)``: the joint moves
*after* its fixed offset and has no angle/displacement offset of its own. So
``theta_i`` and ``d_i`` go into the fixed offset of the *next* frame, never
into the joint, and the chain is::

    world                      (root, fixed, identity)
    └─ frame0                  fixed, offset = table.base    -> DH frame 0
       └─ <joint 1>            revolute/prismatic about z, offset = identity
          └─ frame1            fixed, offset = M_1           -> DH frame 1
             └─ <joint 2>      ...
                   └─ frame<n> fixed, offset = M_n           -> DH frame n
                      └─ tool  fixed, offset = Trans(table.tool)

Frame ``frame<k>`` has exactly the world pose of DH frame k, the joint frames
sit on the origin and z axis of the previous DH frame (moved by q along z for a
prismatic joint, which leaves the axis and the Jacobian unchanged), and the
end-effector frame ``tool`` is the tool point. Everything is in the table's
units (cm, rad; prismatic joint values in cm).

With ``dh_frames=False`` the fixed DH frames are folded into the next joint's
offset (``world -> <joint 1> (offset base) -> <joint 2> (offset M_1) -> ... ->
tool (offset M_n Trans(tool))``): n + 2 frames instead of 2n + 3, about twice
as fast in pytorch-kinematics' level-by-level forward pass, same tool point and
Jacobian, but the DH frames are no longer frames of the chain.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import pytorch_kinematics as pk
import torch
from motionpred.framework.kinematics.dh import DHTable

#: Names of the fixed frames that :func:`dh_to_chain` adds.
WORLD_FRAME = "world"
TOOL_FRAME = "tool"


def dh_frame_name(k: int) -> str:
    """The name of the pytorch-kinematics frame that carries DH frame ``k`` (0 = base)."""
    return f"frame{k}"


def dh_row_matrix(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """The constant part of a DH row, ``Rot_z(theta) Trans_z(d) Trans_x(a) Rot_x(alpha)``, shape (4, 4)."""
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def dh_to_chain(
    table: DHTable,
    joint_names: Sequence[str] | None = None,
    dtype: torch.dtype = torch.float64,
    device: str | torch.device = "cpu",
    limits: tuple[Sequence[float], Sequence[float]] | None = None,
    dh_frames: bool = True,
) -> pk.SerialChain:
    """A pytorch-kinematics serial chain from a standard DH table.

    Parameters
    ----------
    table : DHTable
        The chain: DH rows (``theta, d, a, alpha``), joint types, base pose and
        tool point, in consistent units (here cm and rad).
    joint_names : sequence of str, length n, optional
        Names of the joints (default ``q1 .. qn``); they must be unique and
        differ from the fixed frame names ``world``, ``frame0 .. frame<n>``, ``tool``.
    dtype : torch.dtype
        Float type of the chain (default float64, needed for agreement with the
        numpy backend to 1e-9).
    device : str or torch.device
    limits : pair of sequences of length n, optional
        Lower and upper joint limits stored on the joints (``chain.get_joint_limits()``).
    dh_frames : bool
        Keep a fixed frame ``frame<k>`` at each DH frame k (default); False
        gives the compact chain (see the module docstring).

    Returns
    -------
    pk.SerialChain
        Root frame ``world``, end-effector frame ``tool``; ``n`` actuated
        joints in table order (``chain.get_joint_parameter_names()``), each
        revolute or prismatic about the z axis of the previous DH frame, so
        ``chain.forward_kinematics(q)`` is the tool pose and
        ``chain.jacobian(q)`` its geometric Jacobian, for ``q`` of shape (T, n).
    """
    n = table.dof
    names = [f"q{i + 1}" for i in range(n)] if joint_names is None else [str(name) for name in joint_names]
    if len(names) != n:
        raise ValueError(f"joint_names has {len(names)} names for {n} joints")
    reserved = {WORLD_FRAME, TOOL_FRAME} | {dh_frame_name(k) for k in range(n + 1)}
    clashes = sorted(set(names) & reserved)
    if len(set(names)) != n or clashes:
        raise ValueError(f"joint names must be unique and not one of the fixed frame names; clashes: {clashes}")
    if limits is not None:
        lower, upper = (np.asarray(values, dtype=float) for values in limits)
        if lower.shape != (n,) or upper.shape != (n,):
            raise ValueError(f"limits must be two sequences of {n} values")

    def transform(matrix: np.ndarray | None) -> pk.Transform3d | None:
        if matrix is None:
            return None
        return pk.Transform3d(matrix=torch.as_tensor(matrix, dtype=dtype, device=device), dtype=dtype, device=device)

    def fixed(name: str, offset: np.ndarray | None) -> pk.Frame:
        joint = pk.Joint(f"{name}_fixed", offset=transform(offset), joint_type="fixed", dtype=dtype, device=device)
        return pk.Frame(name, link=pk.Link(name), joint=joint)

    root = fixed(WORLD_FRAME, None)
    parent = root
    # `pending` is the fixed transform between `parent` and the next frame.
    pending: np.ndarray | None = np.asarray(table.base, dtype=float)
    for i in range(n):
        if dh_frames:
            child = fixed(dh_frame_name(i), pending)
            parent.add_child(child)
            parent, pending = child, None
        joint = pk.Joint(
            names[i],
            offset=transform(pending),
            joint_type="prismatic" if table.prismatic[i] else "revolute",
            axis=(0.0, 0.0, 1.0),
            dtype=dtype,
            device=device,
            limits=None if limits is None else (float(lower[i]), float(upper[i])),
        )
        moving = pk.Frame(names[i], link=pk.Link(names[i]), joint=joint)
        parent.add_child(moving)
        parent = moving
        pending = dh_row_matrix(table.theta[i], table.d[i], table.a[i], table.alpha[i])
    if dh_frames:
        child = fixed(dh_frame_name(n), pending)
        parent.add_child(child)
        parent, pending = child, np.eye(4)
    tool = np.eye(4)
    tool[:3, 3] = np.asarray(table.tool, dtype=float)
    assert pending is not None  # set again after the last joint
    parent.add_child(fixed(TOOL_FRAME, pending @ tool))
    chain = pk.Chain(root, dtype=dtype, device=device)
    return pk.SerialChain(chain, TOOL_FRAME, dtype=dtype, device=device)


class TorchKinematics:
    """The pytorch-kinematics backend of the DH model: same methods and numbers as ``NumpyKinematics``.

    Parameters
    ----------
    table : DHTable
    device : str
        Torch device of the chain (``"cpu"``, ``"cuda"``, ...).
    dtype : torch.dtype
        Float type (default float64).

    The numpy-facing methods (``hand_positions``, ``hand_jacobians``,
    ``frame_origins``) take a (T, n) array or tensor and return numpy arrays;
    the ``*_torch`` methods take and return tensors on :attr:`device`, so big
    batches stay on the GPU (and are differentiable through pytorch-kinematics'
    analytical backward).
    """

    def __init__(self, table: DHTable, device: str = "cpu", dtype: torch.dtype = torch.float64) -> None:
        self.table = table
        self.device = torch.device(device)
        self.dtype = dtype
        #: The compact chain, for hand positions and Jacobians.
        self.chain = dh_to_chain(table, dtype=dtype, device=self.device, dh_frames=False)
        self._tool_index = int(self.chain.frame_to_idx[TOOL_FRAME])
        self._frames_chain: pk.SerialChain | None = None

    @property
    def frames_chain(self) -> pk.SerialChain:
        """The chain with a frame at every DH frame (built on first use), for :meth:`frame_origins`."""
        if self._frames_chain is None:
            self._frames_chain = dh_to_chain(self.table, dtype=self.dtype, device=self.device)
            self._origin_indices = self._frames_chain.get_frame_indices(
                *(dh_frame_name(k) for k in range(self.table.dof + 1))
            )
        return self._frames_chain

    # -- torch entries -------------------------------------------------------

    def as_tensor(self, q: np.ndarray | torch.Tensor) -> torch.Tensor:
        """Postures as a (T, n) tensor of this backend's dtype on its device."""
        if isinstance(q, np.ndarray) and not q.flags.writeable:
            q = q.copy()  # torch warns on (and may not own) read-only arrays
        q = torch.as_tensor(q, dtype=self.dtype, device=self.device)
        if q.ndim != 2 or q.shape[1] != self.table.dof:
            raise ValueError(f"postures must have shape (T, n) with n = {self.table.dof}; got {tuple(q.shape)}")
        return q

    def hand_positions_torch(self, q: np.ndarray | torch.Tensor) -> torch.Tensor:
        """(T, n) -> (T, 3) tensor, cm."""
        transforms = self.chain.forward_kinematics_tensor(self.as_tensor(q))
        return transforms[self._tool_index, :, :3, 3]

    def hand_jacobians_torch(self, q: np.ndarray | torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(T, n) -> (T, 3) tensor cm, (T, 3, n) tensor: one forward pass feeds both."""
        q = self.as_tensor(q)
        transforms = self.chain.forward_kinematics_tensor(q)
        jac = self.chain.jacobian_tensor(q, all_transforms=transforms)
        return transforms[self._tool_index, :, :3, 3], jac[:, :3, :]

    def frame_origins_torch(self, q: np.ndarray | torch.Tensor) -> torch.Tensor:
        """(T, n) -> (T, n+1, 3) tensor, cm: origins of DH frames 0..n."""
        chain = self.frames_chain
        transforms = chain.forward_kinematics_tensor(self.as_tensor(q))
        return transforms[self._origin_indices, :, :3, 3].transpose(0, 1)

    # -- the NumpyKinematics interface --------------------------------------

    def hand_positions(self, q: np.ndarray | torch.Tensor) -> np.ndarray:
        """(T, n) -> (T, 3) cm."""
        with torch.no_grad():
            return _numpy(self.hand_positions_torch(q))

    def hand_jacobians(self, q: np.ndarray | torch.Tensor) -> tuple[np.ndarray, np.ndarray]:
        """(T, n) -> (T, 3) cm, (T, 3, n)."""
        with torch.no_grad():
            x, jac = self.hand_jacobians_torch(q)
            return _numpy(x), _numpy(jac)

    def frame_origins(self, q: np.ndarray | torch.Tensor) -> np.ndarray:
        """(T, n) -> (T, n+1, 3) cm."""
        with torch.no_grad():
            return _numpy(self.frame_origins_torch(q))


def _numpy(tensor: torch.Tensor) -> np.ndarray:
    return tensor.detach().to("cpu", torch.float64).numpy()
