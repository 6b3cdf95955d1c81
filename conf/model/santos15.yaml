# santos15: the seed's 15-DOF upper body and right arm (Farrell 2004, "Upper Body Motion
# Prediction", sec. 4.3.1, after Mi 2004) as a standard DH chain from the torso centre
# to a point on the right thumb. The seed's figure and DH table are lost; this table is
# rebuilt from the joint list, the neutral posture and the end-effector of sec. 4.3.1,
# with 50th-percentile male link lengths and published ranges of motion (see `sources`).
#
# Units: angles in degrees, lengths in cm (the loader turns degrees into radians).
# Row i maps frame i-1 to frame i: Rot_z(theta + q_i) Trans_z(d) Trans_x(a) Rot_x(alpha)
# for revolute joints, Trans_z(d + q_i) for the two prismatic ones; joint i turns about
# (slides along) the z axis of frame i-1.
#
# Base frame: origin at the torso centre (waist height, about the L3/L4 level), x forward,
# y to the body's left, z up; the right arm reaches toward -y. Frame 0 is the base frame
# turned by base_rpy = (-90, 0, 0): z0 = +y, x0 = +x, y0 = -z.
#
# ZERO POSTURE (every q = 0): trunk upright, shoulder girdle at rest, right arm held
# straight out to the side at shoulder height (upper arm, forearm and hand along -y), palm
# facing forward, thumb up (the anatomical position with the arm abducted 90 deg).
#   shoulder centre (0, -18, 30), elbow (0, -50.6, 30), wrist (0, -76.2, 30),
#   thumb point (0, -85.7, 33.5).
# NEUTRAL POSTURE (the seed's: q10 = 90, q13 = -90, all others 0): standing, arm hanging
# straight at the side, forearm in mid-position (palm toward the thigh, thumb forward);
# the thumb point is at (3.5, -18, -37.7), beside the thigh.
#
# JOINT AXES at the zero posture (base coordinates; every joint is described again above
# its row):
#    1- 3  lumbar, at the torso centre (0, 0, 0): +y flexion, +x lateral bending to the
#          right, +z axial rotation to the left
#    4- 6  thoracic, at T12/L1 (0, 0, 10): the same three axes
#    7     prismatic along +z: shoulder girdle elevation
#    8     prismatic along +x: shoulder girdle protraction
#    9     -y through the shoulder centre: shoulder flexion (at the zero posture this axis
#          lies along the humerus; with the arm down it is the body's left-right axis)
#   10     +x through the shoulder centre: shoulder adduction (lowers the arm)
#   11     -y along the humerus: external rotation of the humerus
#   12     -z through the elbow: elbow extension (flexion is negative)
#   13     -y along the forearm: forearm supination
#   14     +z through the wrist: wrist flexion
#   15     +x through the wrist: ulnar deviation
# Singular posture: with the arm straight out to the side (q10 = 0), axes 9 and 11 line up.
#
# LINK LENGTHS, 50th-percentile man, stature H = 175.5 cm:
#   torso centre -> thoracic joint (T12/L1)       10    along the trunk
#   torso centre -> shoulder height               30    mid-shoulder (acromion) height 144.4 less waist
#                                                       height 110.2 (Huston 2009), less 4 cm from the
#                                                       acromion down to the glenohumeral centre
#   midline -> shoulder (glenohumeral) centre     18    half the biacromial breadth (about 40 cm,
#                                                       Gordon et al. 1989) less 2 cm
#   upper arm, shoulder -> elbow centre           32.6  0.186 H (Drillis & Contini 1966)
#   forearm, elbow -> wrist centre                25.6  0.146 H (Drillis & Contini 1966)
#   thumb point (L8, -L9, 0) = (9.5, -3.5, 0)           L8 = half the hand length 0.108 H, L9 = 3.5 to
#                                                       the thumb side; -y15 points to the thumb
#
# LIMITS: trunk totals of the thoracolumbar spine from AAOS (1965) (flexion 80, extension
# 25, lateral bending 35 and axial rotation 45 each side), shared between the lumbar and
# thoracic joints after the regional pattern of White & Panjabi (1990): the lumbar spine
# carries most flexion/extension, the thoracic spine most axial rotation. Arm joints from
# Boone & Azen (1979), men (as tabulated by Norkin & White 2016); forearm from Kapandji
# (pronation 85, supination 90 from mid-position); shoulder girdle translations from the
# sternoclavicular ranges of Neumann (2010) on a 17 cm clavicle.
#
# WEIGHTS of the discomfort sum w_i (q_i - qN_i)^2 (q in rad; cm for the prismatic joints):
#   arm joints 1; trunk joints 20 (a trunk angle shared by 2 joints costs 20 theta^2 / 2,
#   the same as santos21's 4 joints of weight 40), so that the seed's reach moves the trunk
#   by a few degrees only (with trunk weights of 5 it leans about 15 deg back and to the
#   left, away from the target); shoulder translations 0.017 per cm^2 = 5 / (17 cm)^2, the cost
#   of turning a 17 cm clavicle with weight 5 (santos21's clavicle weight). The seed chose
#   its weights by trial and error; these were chosen the same way.

# NAMED POSTURES (initial_posture=<name>; deg, cm for prismatic joints):
#   rest: the hand resting on a table in front of the body, the forearm on the table top
#     (z = 0, the torso centre's height), the elbow flexed 90 deg beside the trunk: elbow centre (-4.6, -25.6, 0), wrist (21, -26.6, 0),
#     the thumb point (30, -22, 0) cm. Derived once by benchmarks/derive_rest_posture.py (the least-
#     discomfort posture, this model's weights, with the spine upright, every joint 5 % of its
#     range off its limits, the elbow and wrist centres on the table top, the upper arm square
#     to the forearm and the elbow no nearer the midline than the shoulder) and written here.
#   hanging: the arm hanging beside the trunk: the neutral posture above (the seed's).
postures:
  rest: [0, 0, 0, 0, 0, 0, 1.7, -4.3, -0.54, 76.51, 2.31, -90, -98.98, 27.42, 9.43]
  hanging: [0, 0, 0, 0, 0, 0, 0, 0, 0, 90, 0, 0, -90, 0, 0]

name: dh
label: santos15
description: "15-DOF torso and right arm (6 trunk rotations, 2 shoulder translations, 3 shoulder, elbow, forearm, 2 wrist), 50th-percentile man; seed: Farrell 2004 sec. 4.3.1"
sources: "Farrell 2004 (Upper Body Motion Prediction, sec. 4.3.1) and Mi 2004: joints, neutral posture, end-effector. Link lengths: Drillis & Contini 1966 segment/stature ratios (Winter, Biomechanics and Motor Control of Human Movement, 4th ed. 2009, fig. 4.1) for stature 175.5 cm (Gordon et al. 1989, 1988 ANSUR, men); waist and mid-shoulder heights from Huston, Principles of Biomechanics 2009. Ranges of motion: Boone & Azen 1979 (J Bone Joint Surg Am 61:756), men, via Norkin & White, Measurement of Joint Motion 5th ed. 2016, table A.1; AAOS 1965 (Joint Motion: Method of Measuring and Recording) for the thoracolumbar spine; White & Panjabi 1990 (Clinical Biomechanics of the Spine) for its regional split; Kapandji, The Physiology of the Joints vol. 1, for the forearm; Neumann 2010 (Kinesiology of the Musculoskeletal System, ch. 5) for the sternoclavicular joint."
base_rpy: [-90, 0, 0]   # deg: frame 0 = base turned so that z0 = +y (joint 1 flexes the trunk)
base_xyz: [0, 0, 0]      # cm: frame 0 at the torso centre
tool: [9.5, -3.5, 0]   # cm, in the last frame: (L8, -L9, 0), a point on the thumb
joints:

  # q1 lumbar flexion (+, bending forward) / extension (-). Axis +y through the torso centre.
  # Limits: 45 of the trunk's 80 flexion, 15 of its 25 extension (AAOS 1965; White & Panjabi 1990).
  - {name: lumbar_flexion, type: revolute, theta: 90, d: 0, a: 0, alpha: 90, lower: -15, upper: 45, neutral: 0, weight: 20, part: torso}

  # q2 lumbar lateral bending (+ to the right, - to the left). Axis +x through the torso centre.
  # Limits: 15 of the trunk's 35 each side.
  - {name: lumbar_lateral_bending, type: revolute, theta: -90, d: 0, a: 0, alpha: 90, lower: -15, upper: 15, neutral: 0, weight: 20, part: torso}

  # q3 lumbar axial rotation (+ to the left: the right shoulder comes forward). Axis +z through
  # the torso centre. Limits: 10 of the trunk's 45 each side (the lumbar spine turns little).
  # The row then rises 10 cm to the thoracic joint.
  - {name: lumbar_axial_rotation, type: revolute, theta: -90, d: 10, a: 0, alpha: 90, lower: -10, upper: 10, neutral: 0, weight: 20, part: torso}

  # q4 thoracic flexion (+) / extension (-) at T12/L1. Axis +y through (0, 0, 10).
  # Limits: the remaining 35 flexion and 10 extension.
  - {name: thoracic_flexion, type: revolute, theta: -90, d: 0, a: 0, alpha: 90, lower: -10, upper: 35, neutral: 0, weight: 20, part: torso}

  # q5 thoracic lateral bending (+ to the right). Axis +x through (0, 0, 10). Limits: 20 each side.
  - {name: thoracic_lateral_bending, type: revolute, theta: -90, d: 0, a: 0, alpha: 90, lower: -20, upper: 20, neutral: 0, weight: 20, part: torso}

  # q6 thoracic axial rotation (+ to the left). Axis +z through (0, 0, 10). Limits: 35 each side.
  # The row then rises 20 cm to the top of the thorax, (0, 0, 30).
  - {name: thoracic_axial_rotation, type: revolute, theta: 0, d: 20, a: 0, alpha: 0, lower: -35, upper: 35, neutral: 0, weight: 20, part: torso}

  # q7 shoulder girdle elevation (+, shrug) / depression (-), cm. Axis +z, prismatic (frame 6
  # lies at the top of the thorax, (0, 0, 30); the row then runs 18 cm out to the shoulder centre).
  # Limits: a 17 cm clavicle elevating 45 / depressing 10-15 deg (Neumann 2010): +11 / -4 cm.
  - {name: shoulder_elevation, type: prismatic, theta: 0, d: 0, a: 18, alpha: -90, lower: -4, upper: 11, neutral: 0, weight: 0.017, part: clavicle}

  # q8 shoulder girdle protraction (+, forward) / retraction (-), cm. Axis +x, prismatic.
  # Limits: the clavicle protracting / retracting 15-30 deg from rest (Neumann 2010): +9 / -6 cm.
  - {name: shoulder_protraction, type: prismatic, theta: 90, d: 0, a: 0, alpha: 90, lower: -6, upper: 9, neutral: 0, weight: 0.017, part: clavicle}

  # q9 shoulder flexion (+, arm forward and up) / extension (-, arm back), for the arm at the side.
  # Axis -y through the shoulder centre (0, -18, 30): along the humerus at the zero posture,
  # the body's left-right axis once q10 lowers the arm. Limits: extension 62, flexion 167
  # (Boone & Azen 1979).
  - {name: shoulder_flexion, type: revolute, theta: 0, d: 0, a: 0, alpha: -90, lower: -62, upper: 167, neutral: 0, weight: 1, part: shoulder}

  # q10 shoulder adduction (+, lowers the arm toward the body) / abduction (-, raises it).
  # Axis +x through the shoulder centre. q10 = 0: arm straight out to the side; 90: hanging
  # (neutral); -94: overhead (abduction 184 from hanging, Boone & Azen 1979); 135: 45 across
  # the body (AAOS 1965 adduction 45).
  - {name: shoulder_adduction, type: revolute, theta: 0, d: 0, a: 0, alpha: 90, lower: -94, upper: 135, neutral: 90, weight: 1, part: shoulder}

  # q11 humeral rotation: external (+) / internal (-). Axis -y along the humerus (pointing to the
  # elbow). Limits: internal 69, external 104 (Boone & Azen 1979). The row runs 32.6 cm along the
  # humerus to the elbow.
  - {name: shoulder_rotation, type: revolute, theta: 90, d: 32.6, a: 0, alpha: 90, lower: -69, upper: 104, neutral: 0, weight: 1, part: shoulder}

  # q12 elbow flexion (-) / extension (+, up to straight). Axis -z through the elbow (0, -50.6, 30):
  # at the zero posture flexion swings the forearm forward. Limits: flexion 143, no
  # hyperextension (Boone & Azen 1979).
  - {name: elbow_flexion, type: revolute, theta: 0, d: 0, a: 0, alpha: -90, lower: -143, upper: 0, neutral: 0, weight: 1, part: elbow}

  # q13 forearm supination (+) / pronation (-). Axis -y along the forearm. q13 = 0: palm forward
  # (full supination, 90 from mid-position); -90: mid-position, thumb forward with the arm down
  # (neutral); -175: pronation 85 from mid-position (Kapandji). The row runs 25.6 cm along the
  # forearm to the wrist.
  - {name: forearm_supination, type: revolute, theta: 0, d: 25.6, a: 0, alpha: -90, lower: -175, upper: 0, neutral: -90, weight: 1, part: forearm}

  # q14 wrist flexion (+, toward the palm) / extension (-). Axis +z through the wrist (0, -76.2, 30).
  # Limits: extension 75, flexion 76 (Boone & Azen 1979).
  - {name: wrist_flexion, type: revolute, theta: 90, d: 0, a: 0, alpha: 90, lower: -75, upper: 76, neutral: 0, weight: 1, part: wrist}

  # q15 wrist ulnar deviation (+, toward the little finger) / radial deviation (-). Axis +x through
  # the wrist. Limits: radial 22, ulnar 36 (Boone & Azen 1979). Frame 15: x15 along the hand
  # (-y at zero), -y15 toward the thumb (+z at zero), z15 = +x (palm normal).
  - {name: wrist_ulnar_deviation, type: revolute, theta: 180, d: 0, a: 0, alpha: 0, lower: -22, upper: 36, neutral: 0, weight: 1, part: wrist}
