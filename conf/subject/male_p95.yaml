# @package subject
# The 95th-percentile male of ANSUR 1988 (Gordon et al. 1989, 2208 women and 1774 men of the
# US Army), in stature and body mass: the normal approximation mean + 1.645 SD of
# stature (men 175.58 +- 6.68 cm, women 162.94 +- 6.36 cm) and body mass (men 78.49 +- 11.10 kg,
# women 62.01 +- 8.35 kg). Segment masses and inertias follow de Leva (1996) for this sex.
mass_kg: 96.8
stature_cm: 186.6
sex: male
