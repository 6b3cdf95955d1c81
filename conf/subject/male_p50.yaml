# @package subject
# The 50th-percentile male of ANSUR 1988 (Gordon et al. 1989, 2208 women and 1774 men of the
# US Army), in stature and body mass: the normal approximation mean (the stature: the
# median, 175.5 cm, the stature santos15 and santos21 were drawn for) of
# stature (men 175.58 +- 6.68 cm, women 162.94 +- 6.36 cm) and body mass (men 78.49 +- 11.10 kg,
# women 62.01 +- 8.35 kg). Segment masses and inertias follow de Leva (1996) for this sex.
mass_kg: 78.5
stature_cm: 175.5
sex: male
