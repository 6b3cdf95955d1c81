"""Exports of a run to the tools of the field: OpenSim (.osim, .mot, .trc), BVH and C3D.

:mod:`~motionpred.framework.export.run_motion` reads what a run wrote (problem.json,
trajectory.csv) or what it holds in memory; :mod:`~motionpred.framework.export.writers`
checks a list of formats and writes the files; one module per format writes one file.
"""
