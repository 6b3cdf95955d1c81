"""The axes of the export formats: the turn from the project's base frame to the Y-up frame of OpenSim and
BVH, and rotations as the body-fixed X-Y-Z angles both of them use."""

from __future__ import annotations

import warnings

import numpy as np

#: Rows: the Y-up frame's axes (X forward, Y up, Z to the body's right) in the project's base frame
#: (x forward, y left, z up). ``Y_UP @ p`` turns a base-frame point ``p`` into OpenSim and BVH coordinates.
Y_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


def xyz_angles(rotation: np.ndarray) -> np.ndarray:
    """The body-fixed X-Y-Z angles (rad), shape (3,), of a rotation matrix (3, 3): ``R = Rx(a) Ry(b) Rz(c)``.

    At gimbal lock (``b = +-90 deg``) the angles are not unique; the ones returned give the same rotation.
    """
    from scipy.spatial.transform import Rotation

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return Rotation.from_matrix(rotation).as_euler("XYZ")
