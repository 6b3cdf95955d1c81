"""Virtual markers of a run: one per body part, at the axis of its first joint, and the hand."""

from __future__ import annotations

import numpy as np
from motionpred.framework.export.run_motion import RunMotion
from motionpred.framework.kinematics.dh import frame_origins

#: The label of the hand marker.
HAND = "hand"
#: Markers closer than this to the one before them at every instant are left out, cm.
_SAME_PLACE = 1e-9


def marker_frames(motion: RunMotion) -> list[tuple[str, int]]:
    """The virtual markers of a chain, base to hand, as (label, DH frame) pairs.

    Each body part gets a marker named after it at the origin of the frame its first joint turns about
    (frame i-1 for joint i: ``torso`` at the base of the spine, ``shoulder`` at the shoulder centre,
    ``elbow``, ``wrist``...); a marker that would sit where the one before it sits at every instant is
    left out (a forearm rotation through the elbow centre, say). The hand marker is not among them.
    """
    origins = frame_origins(motion.table, motion.q)
    chosen: list[tuple[str, int]] = []
    for joint, part in enumerate(motion.parts):
        if any(label == part for label, _ in chosen) or part == HAND:
            continue
        if chosen and np.max(np.linalg.norm(origins[:, joint] - origins[:, chosen[-1][1]], axis=1)) < _SAME_PLACE:
            continue
        chosen.append((part, joint))
    return chosen


def virtual_markers(motion: RunMotion) -> tuple[list[str], np.ndarray]:
    """The labels and positions of the virtual markers (:func:`marker_frames`, then ``hand``).

    Returns
    -------
    labels : list of str, length m
    positions : ndarray, shape (T, m, 3)
        cm, base frame; the hand marker is the run's hand point.
    """
    frames = marker_frames(motion)
    origins = frame_origins(motion.table, motion.q)
    positions = np.concatenate([origins[:, [frame for _, frame in frames]], motion.hand[:, None]], axis=1)
    return [label for label, _ in frames] + [HAND], positions
