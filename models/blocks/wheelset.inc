# The wheelset block of Appendix A: a wheelset body, its two wheels rolling at
# Ω = V/r0, the axle's torsion spring and the wheel/rail contact.
#
# Include with:
#   WS      the wheelset body's name;  WL, WR  its left and right wheels
#   X, PSI  the wheelset's absolute lateral displacement and yaw (expressions)
#   XROW, PSIROW   the coordinates whose rows hold the wheelset's own lateral
#           and yaw equations in the report's rows (Appendix A: X and PSI; in a
#           truck the relative coordinates, p. 80)
#   BETA, BETAROW  the axle torsion (and its row), or 0 for a rigid axle
# The including model declares the options of blocks/report_options.inc.

body WS {
  mass m_w
  inertia yaw i_w2
  inertia roll i_w2
  motion lateral = X
  motion yaw = PSI
  # The wheelset rolls as it moves laterally on the rails (Eq. A.47).
  motion roll = a1/a*X
  equation lateral = XROW if report_rows
  equation yaw = PSIROW if report_rows
  # Newton-Euler: the roll equation fixes N_L - N_R (A.42, A.43), whose lateral
  # components through δ0 enter the lateral equation (A.45): the roll equation
  # enters the lateral row with weight δ0/a, not with the kinematic a1/a.
  equation roll = delta0/a*XROW if report_rows
}

# The wheels share the wheelset's motion and spin at Ω = V/r0; the torsion is
# antisymmetric, β_L = -β_R = β/2 (p. 50), and the mean spin perturbation is
# zero by symmetry (Eq. A.33).
body WL on WS at (a, 0, 0) {
  inertia spin i_w1/2
  spin_rate V/r0
  motion spin = BETA/2
  # The report's torsion row is the left wheel equation minus the right (A.40).
  equation spin = BETAROW if report_rows
  # Hypothesis c21_delta1: the gyroscopic yaw moment of the rolling wheels sees a
  # roll of Δ1 x/a instead of a1 x/a; the wheels' roll equation weights stay the wheelset's.
  motion roll = (delta1 - a1)/a*X if c21_delta1
  equation roll = 0 if c21_delta1
}

body WR on WS at (-a, 0, 0) {
  inertia spin i_w1/2
  spin_rate V/r0
  motion spin = -BETA/2
  equation spin = -BETAROW if report_rows
  motion roll = (delta1 - a1)/a*X if c21_delta1
  equation roll = 0 if c21_delta1
}

element axle_torsion {
  direction spin
  between WL and WR
  spring k_ax
  damper d_ax
}

contact WS {
  wheels WL WR
  gauge a
  radius r0
  creep f11, f12, f22, f33
  conicity lambda1
  contact_angle_difference delta1
  load w_app
}
