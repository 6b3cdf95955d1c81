"""The bounds on what a run accepts, each checked before anything of that size is allocated or composed.

A value beyond a bound ends the run with one line that names the field, the value and the bound
(:class:`~motionpred.framework.errors.UserError`). Each bound is far above what the studies here use and far
below what exhausts a workstation; the reason for each value is beside it.
"""

from __future__ import annotations

#: Joints of a kinematic model (DH table rows or a URDF chain's movable joints). The human models
#: here have 15 and 21; a whole-body model with both hands has about 70. Above 100,
#: pytorch-kinematics' URDF chain builder takes seconds and soon overflows Python's recursion limit.
MAX_JOINTS = 100
#: ``<joint>`` elements in a URDF file (fixed ones included). pytorch-kinematics builds the whole
#: tree recursively: a 150-joint chain builds (in about 4 s), a 200-joint one exceeds Python's
#: recursion limit.
MAX_URDF_FILE_JOINTS = 150
#: ``n_time``, the instants on the path. The seed uses 43; 1000 samples a one-second reach every
#: millisecond. The path constraints' Jacobian grows as n_time x 3 x design variables.
MAX_N_TIME = 1000
#: ``trajectory.n_coeffs``, B-spline coefficients per joint. The seed's studies use 8 and 13; the
#: coefficient sweep goes to 15. 100 per joint already resolves features shorter than 1 % of the motion.
MAX_N_COEFFS = 100
#: Design variables of a motion problem (joints x free coefficients). The solvers hold dense
#: square matrices of this size: 4000^2 float64 numbers are 128 MB.
MAX_DESIGN_VARIABLES = 4000
#: A point given in a config (``target``, ``start``), cm from the torso centre. A human reach is
#: under 100 cm; beyond 1e4 cm (100 m) squared distances lose the precision the path tolerance needs.
MAX_POSITION_CM = 1.0e4
#: A waypoint CSV file (``path.file``), bytes. A waypoint every millisecond for 15 minutes
#: (900,000 rows of t,x,y,z, about 30 bytes each) is 27 MB; pandas holds a few times the file's size.
MAX_WAYPOINT_FILE_BYTES = 32 * 2**20
#: A model file (YAML table or URDF), bytes. A 100-joint DH table is about 20 KB and a full
#: humanoid robot's URDF about 0.5 MB (meshes are separate files).
MAX_MODEL_FILE_BYTES = 8 * 2**20
#: A YAML config file in a config folder (``--config-dir``), bytes. The largest built-in config is
#: under 10 KB; a 100-joint model table about 20 KB.
MAX_CONFIG_FILE_BYTES = 2**20
#: Nodes of a YAML document once its aliases are expanded (every mapping, list and scalar counts
#: one). A 100-joint model table has about 2,500; a YAML "billion laughs" file of a few hundred
#: bytes has 10^9.
MAX_YAML_NODES = 100_000
#: YAML files looked at in one config folder (``--config-dir``), so that a folder given by mistake
#: (a home folder) is refused instead of read for minutes.
MAX_CONFIG_FILES = 2000
#: ``restarts``, extra solves from perturbed starts. The studies here use up to 8; each restart keeps
#: its result until the best is chosen, so 1e9 of them grew to gigabytes before failing.
MAX_RESTARTS = 1000
#: The most retries of a failed attempt (``strategy.retries``), each a whole solve.
MAX_RETRIES = 100
#: ``threads``, BLAS and OpenMP threads per process. The largest workstations have a few hundred cores.
MAX_THREADS = 1024
#: Levels of nesting of a YAML document (a config is about 6 deep, a model table 4). Python's YAML
#: loader recurses once per level and exceeds the recursion limit at a few thousand.
MAX_YAML_DEPTH = 100
