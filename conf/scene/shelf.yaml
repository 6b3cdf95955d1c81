# @package obstacles
# A shelf board ahead of the right shoulder at about its height (santos21's shoulder centre at
# z = 31 cm at rest): 40 cm deep (x 30 to 70), 60 cm wide (y -60 to 0), 2 cm thick (z 29 to 31), cm.
# A target above it (e.g. target=[45,-30,40]) or below it (target=[50,-30,15]) is reached around its edges.
boxes:
  - center: [50.0, -30.0, 30.0]
    size: [40.0, 60.0, 2.0]
