# santos21: the seed's 21-DOF upper body and right arm (Farrell 2004, "Upper Body Motion
# Prediction", sec. 4.4.1; the 21-DOF model of Farrell & Marler 2004) as a standard DH
# chain from the torso centre to a point on the right middle finger. The seed's figure and
# DH table are lost; this table is rebuilt from the joint list, the neutral posture and the
# end-effector of sec. 4.4.1, with 50th-percentile male link lengths and published ranges
# of motion (see `sources`).
#
# Units: angles in degrees, lengths in cm (the loader turns degrees into radians).
# Row i maps frame i-1 to frame i: Rot_z(theta + q_i) Trans_z(d) Trans_x(a) Rot_x(alpha);
# joint i turns about the z axis of frame i-1.
#
# Base frame: origin at the torso centre (waist height, about the L3/L4 level), x forward,
# y to the body's left, z up; the right arm reaches toward -y. Frame 0 is the base frame
# turned by base_rpy = (-90, 0, 0): z0 = +y, x0 = +x, y0 = -z.
#
# ZERO POSTURE (every q = 0): spine upright, clavicle horizontal and straight out to the
# side (in the frontal plane), right arm held straight out to the side (upper arm, forearm
# and hand along -y), thumb up, palm facing forward and turned 35 deg toward the floor.
#   sternoclavicular joint (4, -3, 24), shoulder centre (4, -20, 24), elbow (4, -52.6, 24),
#   wrist (4, -78.2, 24), fingertip (4, -97.2, 24).
# NEUTRAL POSTURE (the seed's, deg): 0 x 12, -15, 20, 100, -10, -80, -35, 0, 0, 15:
# standing, clavicle retracted 15 and raised 20, arm hanging (100 - 20 = 80 deg below the
# horizontal, 10 deg extended), humerus turned in 80 so that the elbow bends forward,
# elbow bent 35, forearm in mid-position (palm toward the thigh, thumb forward), wrist in
# 15 deg ulnar deviation: shoulder centre (-0.1, -18.4, 29.8), elbow (-7, -22.4, -1.8),
# wrist (2.6, -22.7, -25.5), fingertip (5.1, -24, -44.3), beside the thigh.
#
# JOINT AXES at the zero posture (base coordinates; every joint is described again above
# its row). Each spine joint has three axes, +y flexion, +x lateral bending to the right,
# +z axial rotation to the left:
#    1- 3  lower lumbar, at the torso centre (0, 0, 0)
#    4- 6  thoracolumbar (T12/L1), (0, 0, 10)
#    7- 9  mid-thoracic (T6/T7), (0, 0, 17)
#   10-12  upper thoracic (T2/T3), (0, 0, 24)
#   13     +z through the sternoclavicular joint (4, -3, 24): clavicle protraction
#   14     -x through the sternoclavicular joint: clavicle elevation
#   15     +x through the shoulder centre (4, -20, 24): shoulder adduction (lowers the arm)
#   16     +z through the shoulder centre: shoulder flexion (horizontal flexion at zero)
#   17     -y along the humerus: external rotation of the humerus
#   18     (cos 35, 0, -sin 35) through the elbow: elbow extension (flexion is negative)
#   19     -y along the forearm: forearm supination
#   20     (sin 35, 0, cos 35) through the wrist: wrist flexion
#   21     (cos 35, 0, -sin 35) through the wrist: ulnar deviation
# The 35 deg tilt of axes 18-21 about the humerus sets where humeral rotation counts from:
# it makes the seed's neutral -80 bring the forearm into a sagittal plane beside the body.
# Singular posture: with the humerus along x (arm straight forward or back), axes 15 and 17
# line up.
#
# LINK LENGTHS, 50th-percentile man, stature H = 175.5 cm:
#   spine joints 10, 7, 7 cm apart, from the torso centre (L3/L4) to the upper thorax
#   upper thoracic joint -> sternoclavicular joint   5    4 forward, 3 to the right
#   clavicle, sternoclavicular joint -> shoulder     17   placed so that the neutral posture
#                                                         puts the shoulder centre where santos15's
#                                                         is: 30 above the torso centre (mid-shoulder
#                                                         height 144.4 less waist height 110.2,
#                                                         Huston 2009, less 4 cm to the joint centre)
#                                                         and 18 from the midline (half the biacromial
#                                                         breadth, about 40 cm, Gordon et al. 1989,
#                                                         less 2 cm)
#   upper arm, shoulder -> elbow centre             32.6  0.186 H (Drillis & Contini 1966)
#   forearm, elbow -> wrist centre                  25.6  0.146 H
#   hand, wrist -> middle fingertip (d, 0, 0)       19    0.108 H
#
# LIMITS: trunk totals of the thoracolumbar spine from AAOS (1965) (flexion 80, extension
# 25, lateral bending 35 and axial rotation 45 each side), shared between the four spine
# joints after the regional pattern of White & Panjabi (1990): the lumbar joints carry most
# flexion/extension, the thoracic ones most axial rotation. Clavicle from Neumann (2010):
# elevation 45, depression 10, protraction and retraction 15-30 from rest. Arm joints from
# Boone & Azen (1979), men (as tabulated by Norkin & White 2016); forearm from Kapandji
# (pronation 85, supination 90 from mid-position).
#
# WEIGHTS of the discomfort sum w_i (q_i - qN_i)^2 (q in rad): arm joints 1; clavicle 5;
# spine joints 40 (a trunk angle shared by 4 joints costs 40 theta^2 / 4, the same as
# santos15's 2 joints of weight 20), so that the seed's reach moves the trunk by a few
# degrees only: with spine weights of 5, posture prediction for the seed target leans the
# trunk about 20 deg back and 30 deg to the left, away from the target (it straightens the
# elbow toward its neutral). The seed chose its weights by trial and error; these were
# chosen the same way.

# NAMED POSTURES (initial_posture=<name>; deg, cm for prismatic joints):
#   rest: the hand resting on a table in front of the body, the forearm on the table top
#     (z = 0, the torso centre's height), the elbow flexed 90 deg beside the trunk: elbow centre (-2, -26.5, 0), wrist (23.6, -26.7, 0),
#     the middle fingertip (42, -22, 0) cm. Derived once by benchmarks/derive_rest_posture.py (the least-
#     discomfort posture, this model's weights, with the spine upright, every joint 5 % of its
#     range off its limits, the elbow and wrist centres on the table top, the upper arm square
#     to the forearm and the elbow no nearer the midline than the shoulder) and written here.
#   hanging: the arm hanging beside the trunk: the neutral posture above (the seed's).
postures:
  rest: [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, -22.7, 25.25, 99.88, 6.18, -76.37, -90, 3.75, 14.41, -3.23]
  hanging: [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, -15, 20, 100, -10, -80, -35, 0, 0, 15]

name: dh
label: santos21
description: "21-DOF torso and right arm (4 spine joints x 3, 2 clavicle, 3 shoulder, elbow, forearm, 2 wrist), 50th-percentile man; seed: Farrell 2004 sec. 4.4.1"
sources: "Farrell 2004 (Upper Body Motion Prediction, sec. 4.4.1) and Farrell & Marler 2004: joints, neutral posture, end-effector. Link lengths: Drillis & Contini 1966 segment/stature ratios (Winter, Biomechanics and Motor Control of Human Movement, 4th ed. 2009, fig. 4.1) for stature 175.5 cm (Gordon et al. 1989, 1988 ANSUR, men); waist and mid-shoulder heights from Huston, Principles of Biomechanics 2009. Ranges of motion: Boone & Azen 1979 (J Bone Joint Surg Am 61:756), men, via Norkin & White, Measurement of Joint Motion 5th ed. 2016, table A.1; AAOS 1965 (Joint Motion: Method of Measuring and Recording) for the thoracolumbar spine; White & Panjabi 1990 (Clinical Biomechanics of the Spine) for its regional split; Kapandji, The Physiology of the Joints vol. 1, for the forearm; Neumann 2010 (Kinesiology of the Musculoskeletal System, ch. 5) for the sternoclavicular joint."
base_rpy: [-90, 0, 0]   # deg: frame 0 = base turned so that z0 = +y (joint 1 flexes the trunk)
base_xyz: [0, 0, 0]      # cm: frame 0 at the torso centre
tool: [19, 0, 0]   # cm, in the last frame: (d, 0, 0), the middle fingertip, d = hand length
joints:

  # q1 lower lumbar flexion (+, forward) / extension (-). Axis +y through the torso centre (0, 0, 0).
  # Limits: flexion 25, extension 10 (of the trunk's 80 / 25).
  - {name: lumbar_flexion, type: revolute, theta: 90, d: 0, a: 0, alpha: 90, lower: -10, upper: 25, neutral: 0, weight: 40, part: torso}

  # q2 lower lumbar lateral bending (+ to the right). Axis +x through the torso centre (0, 0, 0).
  # Limits: 8 each side (of the trunk's 35).
  - {name: lumbar_lateral_bending, type: revolute, theta: -90, d: 0, a: 0, alpha: 90, lower: -8, upper: 8, neutral: 0, weight: 40, part: torso}

  # q3 lower lumbar axial rotation (+ to the left: the right shoulder comes
  # forward). Axis +z through the torso centre (0, 0, 0). Limits: 4 each side (of the trunk's 45).
  # The row then rises 10 cm to the thoracolumbar joint.
  - {name: lumbar_axial_rotation, type: revolute, theta: -90, d: 10, a: 0, alpha: 90, lower: -4, upper: 4, neutral: 0, weight: 40, part: torso}

  # q4 thoracolumbar (T12/L1) flexion (+, forward) / extension (-). Axis +y through (0, 0, 10).
  # Limits: flexion 25, extension 7 (of the trunk's 80 / 25).
  - {name: thoracolumbar_flexion, type: revolute, theta: -90, d: 0, a: 0, alpha: 90, lower: -7, upper: 25, neutral: 0, weight: 40, part: torso}

  # q5 thoracolumbar (T12/L1) lateral bending (+ to the right). Axis +x through (0, 0, 10).
  # Limits: 9 each side (of the trunk's 35).
  - {name: thoracolumbar_lateral_bending, type: revolute, theta: -90, d: 0, a: 0, alpha: 90, lower: -9, upper: 9, neutral: 0, weight: 40, part: torso}

  # q6 thoracolumbar (T12/L1) axial rotation (+ to the left: the right shoulder comes
  # forward). Axis +z through (0, 0, 10). Limits: 6 each side (of the trunk's 45).
  # The row then rises 7 cm to the mid-thoracic joint.
  - {name: thoracolumbar_axial_rotation, type: revolute, theta: -90, d: 7, a: 0, alpha: 90, lower: -6, upper: 6, neutral: 0, weight: 40, part: torso}

  # q7 mid-thoracic (T6/T7) flexion (+, forward) / extension (-). Axis +y through (0, 0, 17).
  # Limits: flexion 15, extension 4 (of the trunk's 80 / 25).
  - {name: midthoracic_flexion, type: revolute, theta: -90, d: 0, a: 0, alpha: 90, lower: -4, upper: 15, neutral: 0, weight: 40, part: torso}

  # q8 mid-thoracic (T6/T7) lateral bending (+ to the right). Axis +x through (0, 0, 17).
  # Limits: 9 each side (of the trunk's 35).
  - {name: midthoracic_lateral_bending, type: revolute, theta: -90, d: 0, a: 0, alpha: 90, lower: -9, upper: 9, neutral: 0, weight: 40, part: torso}

  # q9 mid-thoracic (T6/T7) axial rotation (+ to the left: the right shoulder comes
  # forward). Axis +z through (0, 0, 17). Limits: 15 each side (of the trunk's 45).
  # The row then rises 7 cm to the upper thoracic joint.
  - {name: midthoracic_axial_rotation, type: revolute, theta: -90, d: 7, a: 0, alpha: 90, lower: -15, upper: 15, neutral: 0, weight: 40, part: torso}

  # q10 upper thoracic (T2/T3) flexion (+, forward) / extension (-). Axis +y through (0, 0, 24).
  # Limits: flexion 15, extension 4 (of the trunk's 80 / 25).
  - {name: upperthoracic_flexion, type: revolute, theta: -90, d: 0, a: 0, alpha: 90, lower: -4, upper: 15, neutral: 0, weight: 40, part: torso}

  # q11 upper thoracic (T2/T3) lateral bending (+ to the right). Axis +x through (0, 0, 24).
  # Limits: 9 each side (of the trunk's 35).
  - {name: upperthoracic_lateral_bending, type: revolute, theta: -90, d: 0, a: 0, alpha: 90, lower: -9, upper: 9, neutral: 0, weight: 40, part: torso}

  # q12 upper thoracic (T2/T3) axial rotation (+ to the left: the right shoulder comes
  # forward). Axis +z through (0, 0, 24). Limits: 20 each side (of the trunk's 45).
  # The row then runs 5 cm (4 forward, 3 to the right) to the sternoclavicular joint.
  - {name: upperthoracic_axial_rotation, type: revolute, theta: 53.130102, d: 0, a: 5, alpha: 0, lower: -20, upper: 20, neutral: 0, weight: 40, part: torso}

  # q13 clavicle protraction (+, shoulder forward) / retraction (-). Axis +z through the
  # sternoclavicular joint (4, -3, 24). Neutral -15: retracted 15, about its resting angle behind
  # the frontal plane. Limits: 30 of protraction and 30 of retraction from rest (Neumann 2010).
  - {name: clavicle_protraction, type: revolute, theta: -53.130102, d: 0, a: 0, alpha: 90, lower: -45, upper: 15, neutral: -15, weight: 5, part: clavicle}

  # q14 clavicle elevation (+, shoulder up) / depression (-). Axis -x through the sternoclavicular
  # joint (at zero). q14 = 0: clavicle horizontal. Limits: elevation 45, depression 10 (Neumann
  # 2010). The row then runs 17 cm along the clavicle to the shoulder centre.
  - {name: clavicle_elevation, type: revolute, theta: 0, d: 0, a: 17, alpha: 180, lower: -10, upper: 45, neutral: 20, weight: 5, part: clavicle}

  # q15 shoulder adduction (+, lowers the arm toward the body) / abduction (-, raises it). Axis +x
  # through the shoulder centre (4, -20, 24) at zero. q15 = 0: arm straight out to the side; 100
  # (with q14 = 20): hanging, the neutral; -84: overhead (abduction 184 from hanging, Boone & Azen
  # 1979); 145: 45 across the body (AAOS 1965 adduction 45).
  - {name: shoulder_adduction, type: revolute, theta: 0, d: 0, a: 0, alpha: 90, lower: -84, upper: 145, neutral: 100, weight: 1, part: shoulder}

  # q16 shoulder flexion (+, arm forward and up) / extension (-, arm back). Axis +z through the
  # shoulder centre at zero (there it swings the arm forward horizontally); with the arm down it
  # is the body's left-right axis. Neutral -10: the arm hangs 10 deg behind the vertical. Limits:
  # extension 62, flexion 167 (Boone & Azen 1979).
  - {name: shoulder_flexion, type: revolute, theta: 90, d: 0, a: 0, alpha: 90, lower: -62, upper: 167, neutral: -10, weight: 1, part: shoulder}

  # q17 humeral rotation: external (+) / internal (-). Axis -y along the humerus (pointing to the
  # elbow). Neutral -80: the anatomical rotation (elbow bending forward). Limits from there:
  # internal 69, external 104 (Boone & Azen 1979). The row runs 32.6 cm along the humerus to
  # the elbow.
  - {name: shoulder_rotation, type: revolute, theta: 55, d: 32.6, a: 0, alpha: 90, lower: -149, upper: 24, neutral: -80, weight: 1, part: shoulder}

  # q18 elbow flexion (-) / extension (+, up to straight). Axis (cos 35, 0, -sin 35) through the
  # elbow (4, -52.6, 24) at zero. Neutral -35: slightly bent. Limits: flexion 143, no
  # hyperextension (Boone & Azen 1979).
  - {name: elbow_flexion, type: revolute, theta: 0, d: 0, a: 0, alpha: -90, lower: -143, upper: 0, neutral: -35, weight: 1, part: elbow}

  # q19 forearm supination (+) / pronation (-). Axis -y along the forearm. q19 = 0: mid-position
  # (thumb on the side the elbow bends toward: forward with the arm hanging). Limits: pronation
  # 85, supination 90 (Kapandji). The row runs 25.6 cm along the forearm to the wrist.
  - {name: forearm_supination, type: revolute, theta: 90, d: 25.6, a: 0, alpha: 90, lower: -85, upper: 90, neutral: 0, weight: 1, part: forearm}

  # q20 wrist flexion (+, toward the palm) / extension (-). Axis (sin 35, 0, cos 35) through the
  # wrist (4, -78.2, 24) at zero. Limits: extension 75, flexion 76 (Boone & Azen 1979).
  - {name: wrist_flexion, type: revolute, theta: -90, d: 0, a: 0, alpha: 90, lower: -75, upper: 76, neutral: 0, weight: 1, part: wrist}

  # q21 wrist ulnar deviation (+, toward the little finger) / radial deviation (-). Axis
  # (cos 35, 0, -sin 35) through the wrist at zero. Neutral 15: slight ulnar deviation. Limits:
  # radial 22, ulnar 36 (Boone & Azen 1979). Frame 21: x21 along the hand (-y at zero), z21 the
  # palm normal, y21 toward the little finger; the tool is 19 cm along x21.
  - {name: wrist_ulnar_deviation, type: revolute, theta: 180, d: 0, a: 0, alpha: 0, lower: -22, upper: 36, neutral: 15, weight: 1, part: wrist}
