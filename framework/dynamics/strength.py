"""Joint strength by body part: the scale of the torque objectives.

Mean maximal voluntary static joint moments of young adults as tabulated by
Chaffin, Andersson & Martin, Occupational Biomechanics (4th ed. 2006, ch. 6,
after Stobbe 1982 and Schanne 1972), rounded, averaged over the two directions
of each joint (flexion and extension, abduction and adduction, ...): trunk 150,
shoulder 60, elbow 60, forearm (pronation, supination) 8, wrist 10 N m for men.
The shoulder girdle's prismatic joints of santos15 take the force of a shrug,
about 400 N (70 N m at the 17 cm clavicle of santos21's revolute girdle). Women's values are 0.6 of men's for the arm and 0.65 for the trunk
(the ratios of the same tables). A part the table lacks takes the shoulder's.
"""

from __future__ import annotations

import numpy as np

#: Men's strength by body part: N m for revolute joints.
MALE_STRENGTH_NM = {"torso": 150.0, "clavicle": 70.0, "shoulder": 60.0, "elbow": 60.0, "forearm": 8.0, "wrist": 10.0}
#: Men's strength of a prismatic joint (the shoulder girdle's elevation and protraction), N.
MALE_STRENGTH_N = 400.0
#: Women's strength as a share of men's: the trunk and the rest.
FEMALE_RATIO = {"torso": 0.65, "default": 0.6}


def joint_strength(parts: list[str] | tuple[str, ...], prismatic: np.ndarray, sex: str) -> np.ndarray:
    """Strength of each joint, shape (n,): N m (revolute) or N (prismatic), for ``sex`` male or female."""
    values = np.array(
        [
            MALE_STRENGTH_N if slides else MALE_STRENGTH_NM.get(part, MALE_STRENGTH_NM["shoulder"])
            for part, slides in zip(parts, prismatic)
        ]
    )
    if sex == "female":
        values *= np.array([FEMALE_RATIO.get(part, FEMALE_RATIO["default"]) for part in parts])
    return values
