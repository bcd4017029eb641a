"""The thesis's published numbers (M. Gessato 2022), for side-by-side tables (no rospy).

Fig. 4.9 (section 4.3.1): the mean detected force per axis over 5 trials of a force applied
with Gazebo's ``apply_body_wrench`` on ``panda::panda_link7`` at t = 1 s for 1 s, read from the
simulated robot's external-force output. Chapter 5 gives no numbers for Figs. 5.2-5.5, only
what they show; :data:`CHAPTER5_CLAIMS` quotes that.
"""

#: Applied force (N, x y z) -> detected mean force (N, x y z), Fig. 4.9.
FIG_4_9_DETECTED_N = {
    (0.0, 0.0, -100.0): (1.09139993, 2.16241008, -97.70049431),
    (0.0, 0.0, -200.0): (21.59944005, 51.14536835, -181.70944067),
    (0.0, 0.0, -300.0): (62.05243563, 116.2809414, -260.48555074),
    (0.0, 0.0, -400.0): (94.6411498, 168.29781557, -321.72043372),
    (0.0, 100.0, 0.0): (0.28699017, 99.9067538, 0.45664435),
    (0.0, 200.0, 0.0): (-5.01089668, 187.9990661, -38.49547131),
    (100.0, 0.0, 0.0): (101.75437511, -0.11435087, 1.77807282),
    (200.0, 0.0, 0.0): (197.8009086, -12.05770931, -20.8945028),
}

#: The detected force at rest (N), section 4.3.1.
AT_REST_RESIDUAL_N = (0.18, 0.32, -1.80)

#: The text's own percentages of Fig. 4.9 (z rows) and its cross-axis leakage.
TEXT_RATIOS = {-100.0: 0.97, -200.0: 0.90, -300.0: 0.86, -400.0: 0.80}
TEXT_LEAKAGE = {100.0: 0.03, 200.0: 0.27, 400.0: 0.50}

#: What chapter 5 says of each figure (it prints no numbers).
CHAPTER5_CLAIMS = {
    "workspace": "Fig. 5.2: after the approach the EE stays really close to the border, "
                 "below it (mean error negative)",
    "path": "Fig. 5.3: the 10 s circle is followed; a too short travel time gives a "
            "rhomboidal shape",
    "stiffness": "Fig. 5.4: 5 N down for 2 s, 'the error is really low'",
    "force_control": "Fig. 5.5: 25 N on z for 0.5 s; with the feature the EE moves faster "
                     "along the force and returns only after the force is gone",
    "hand_guiding": "proposed as future work (chapter 6), not run",
}


def thesis_detected_n(applied_n):
    """Fig. 4.9's detected force for an applied force (None if the thesis has no such row)."""
    key = tuple(float(v) for v in applied_n)
    return FIG_4_9_DETECTED_N.get(key)
