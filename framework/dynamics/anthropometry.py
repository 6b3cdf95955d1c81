"""Segment inertial parameters of de Leva (1996), adjusting Zatsiorsky-Seluyanov's, and the subject.

de Leva P. (1996) Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters.
J Biomech 29(9):1223-1230, table 4. For each segment: its mass as a share of body
mass, the position of its centre of mass along the segment from its proximal
(for the head and trunk segments: cranial) endpoint as a share of the segment's
length, and the radii of gyration about the sagittal, transverse and longitudinal
axes through the centre of mass as shares of the segment's length. The segment
lengths are the mean lengths of de Leva's samples (mm), whose mean stature is
174.1 cm (men, 73.0 kg) and 173.5 cm (women, 61.9 kg): lengths scale by
``stature / reference stature``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
from motionpred.framework.errors import UserError

#: Sexes of the table.
SEXES = ("male", "female")
#: Mean stature (cm) and body mass (kg) of de Leva's samples.
REFERENCE_STATURE_CM = {"male": 174.1, "female": 173.5}
REFERENCE_MASS_KG = {"male": 73.0, "female": 61.9}
#: Statures (cm) the table is used for: about the range of ANSUR II (Gordon et al. 2014), 141-199 cm.
STATURE_RANGE_CM = (140.0, 200.0)
#: Body masses (kg) accepted.
MASS_RANGE_KG = (30.0, 200.0)
#: The stature (cm) the santos15 and santos21 link lengths were drawn for (ANSUR 1988 men, median).
MODEL_REFERENCE_STATURE_CM = 175.5


@dataclass(frozen=True)
class Segment:
    """One row of de Leva's table 4.

    Attributes
    ----------
    mass : float
        Share of body mass.
    com : float
        Centre of mass from the proximal (cranial) endpoint, share of the length.
    r_sagittal, r_transverse, r_longitudinal : float
        Radii of gyration about the sagittal, transverse and longitudinal axes, shares of the length.
    length_mm : float
        Mean segment length of the sample, mm.
    """

    mass: float
    com: float
    r_sagittal: float
    r_transverse: float
    r_longitudinal: float
    length_mm: float


def _row(mass: float, com: float, sag: float, trans: float, long: float, length: float) -> Segment:
    return Segment(mass / 100.0, com / 100.0, sag / 100.0, trans / 100.0, long / 100.0, length)


#: de Leva 1996, table 4 (percent; lengths mm). Endpoints: head VERT-CERV, upper trunk CERV-XYPH,
#: middle trunk XYPH-OMPH, lower trunk OMPH-MIDH, upper arm SJC-EJC, forearm EJC-WJC, hand WJC-MET3.
DE_LEVA_1996 = {
    "male": {
        "head": _row(6.94, 59.76, 36.2, 37.6, 31.2, 242.9),
        "upper_trunk": _row(15.96, 50.66, 50.5, 32.0, 46.5, 242.1),
        "middle_trunk": _row(16.33, 45.02, 48.2, 38.3, 46.8, 215.5),
        "lower_trunk": _row(11.17, 61.15, 61.5, 55.1, 58.7, 145.7),
        "upper_arm": _row(2.71, 57.72, 28.5, 26.9, 15.8, 281.7),
        "forearm": _row(1.62, 45.74, 27.6, 26.5, 12.1, 268.9),
        "hand": _row(0.61, 79.00, 62.8, 51.3, 40.1, 86.2),
    },
    "female": {
        "head": _row(6.68, 58.94, 33.0, 35.9, 31.8, 243.7),
        "upper_trunk": _row(15.45, 50.50, 46.6, 31.4, 44.9, 228.0),
        "middle_trunk": _row(14.65, 45.12, 43.3, 35.4, 41.5, 205.3),
        "lower_trunk": _row(12.47, 49.20, 43.3, 40.2, 44.4, 181.5),
        "upper_arm": _row(2.55, 57.54, 27.8, 26.0, 14.8, 275.1),
        "forearm": _row(1.38, 45.59, 26.1, 25.7, 9.4, 264.3),
        "hand": _row(0.56, 74.74, 53.1, 45.4, 33.5, 78.0),
    },
}


@dataclass(frozen=True)
class Subject:
    """The person who moves.

    Attributes
    ----------
    mass_kg : float
        Body mass, kg.
    stature_cm : float
        Stature, cm.
    sex : str
        ``"male"`` or ``"female"``: which columns of de Leva's table apply.
    """

    mass_kg: float
    stature_cm: float
    sex: str

    def segment(self, name: str) -> Segment:
        """The segment's row of de Leva's table for the subject's sex."""
        return DE_LEVA_1996[self.sex][name]

    def segment_mass(self, name: str) -> float:
        """The segment's mass, kg."""
        return self.segment(name).mass * self.mass_kg

    def table_length(self, name: str) -> float:
        """de Leva's mean length of the segment scaled to the subject's stature, m."""
        return self.segment(name).length_mm / 1000.0 * self.stature_cm / REFERENCE_STATURE_CM[self.sex]


#: The default subject: the 50th-percentile man the models' link lengths were drawn for
#: (ANSUR 1988, Gordon et al. 1989: stature 175.5 cm, body mass 78.5 kg).
DEFAULT_SUBJECT = Subject(mass_kg=78.5, stature_cm=MODEL_REFERENCE_STATURE_CM, sex="male")


def subject_from_config(node: Mapping[str, Any] | None) -> Subject:
    """The ``subject`` config node as a :class:`Subject` (the default subject where None).

    Raises
    ------
    UserError
        Where ``subject.mass_kg``, ``subject.stature_cm`` or ``subject.sex`` is out of range.
    """
    if node is None:
        return DEFAULT_SUBJECT
    if not isinstance(node, Mapping):
        raise UserError(f"subject must be a mapping with mass_kg, stature_cm and sex; got {node!r}")
    mass = _number_in("subject.mass_kg", node.get("mass_kg", DEFAULT_SUBJECT.mass_kg), MASS_RANGE_KG, "kg")
    stature = _number_in(
        "subject.stature_cm", node.get("stature_cm", DEFAULT_SUBJECT.stature_cm), STATURE_RANGE_CM, "cm"
    )
    sex = node.get("sex", DEFAULT_SUBJECT.sex)
    if sex not in SEXES:
        raise UserError(f"subject.sex {sex!r} is not known; accepted: {', '.join(SEXES)}")
    return Subject(mass_kg=mass, stature_cm=stature, sex=sex)


def _number_in(field: str, value: Any, bounds: tuple[float, float], unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
        raise UserError(f"{field} must be a number in [{bounds[0]:g}, {bounds[1]:g}] {unit}; got {value!r}")
    if not bounds[0] <= value <= bounds[1]:
        raise UserError(f"{field} must lie in [{bounds[0]:g}, {bounds[1]:g}] {unit}; got {value!r}")
    return float(value)
