# @package obstacles
# A table top ahead of the standing body, at the height the rest posture's forearm lies on
# (docs/initial_postures.md: the elbow and wrist centres at z = 0; santos21's forearm capsule,
# radius 3.47 cm, touches the top, santos15's, 3.07 cm, lies 0.4 cm above it). The top's near edge
# is 10 cm ahead of the torso centre, at the belly; the elbow hangs off it, beside the trunk.
# A box 80 cm deep (x 10 to 90), 120 cm wide (y -80 to 40), 3 cm thick (z -6.5 to -3.5), cm.
boxes:
  - center: [50.0, -20.0, -5.0]
    size: [80.0, 120.0, 3.0]
