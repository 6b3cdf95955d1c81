# Clamped B-splines, evenly spaced knots, end coefficients fixed to the end postures.
name: bspline
n_coeffs: 8                # per joint; >= degree+1 (>= degree+3 with zero_end_velocity, >= degree+5 with both)
degree: 3
zero_end_velocity: true    # first two and last two coefficients equal
zero_end_acceleration: false  # true: first three and last three equal (at rest in acceleration too)
