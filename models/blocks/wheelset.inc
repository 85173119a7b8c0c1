# The wheelset block of Appendix A: a wheelset with lateral displacement x and
# yaw psi on a suspension to a rigid truck that moves down tangent track at speed
# V (the `track` frame), with wheel/rail contact. The including model declares
# the coordinates x and psi and the two wheel bodies wheel_l and wheel_r.

option report_rows "rows formed as the report forms them: the roll equation eliminated through the normal forces into the lateral row (Eqs. A.42-A.45), the torsion row the difference of the two wheel equations (A.38-A.40)"
variant consistent off report_rows "Lagrange's equations in the same coordinates (virtual work with the kinematic maps)"
# A hypothesis about the report's own runs, off in the nominal model: see the
# wheel bodies of the including model and `railstab reproduce`.
option c21_delta1 off "hypothesis: the report's runs had Δ1 where Eq. A.49 and Table A.1 print a1 in c21 (the gyroscopic yaw moment of the rolling wheels); with Table 3.1's Δ1 = 0 that moment vanishes"
variant c21_delta1 on c21_delta1 "the report's equations with Δ1 in place of a1 in c21 (hypothesis tested against Table 3.1's 415 fps)"

body wheelset {
  mass m_w
  inertia yaw i_w2
  inertia roll i_w2
  motion lateral = x
  motion yaw = psi
  # The wheelset rolls as it moves laterally on the rails (Eq. A.47).
  motion roll = a1/a*x
  # Newton-Euler: the roll equation fixes N_L - N_R (A.42, A.43), whose lateral
  # components through δ0 enter the lateral equation (A.45): the roll equation
  # enters row x with weight δ0/a, not with the kinematic a1/a.
  equation roll = delta0/a*x if report_rows
}

element lateral_suspension {
  direction lateral
  between wheelset and track
  spring k_xp
  damper d_xp
  count 2
}

element yaw_suspension {
  direction yaw
  between wheelset and track
  spring k_psi
  damper d_psi
}

contact wheelset {
  wheels wheel_l wheel_r
  gauge a
  radius r0
  creep f11, f12, f22, f33
  conicity lambda1
  contact_angle_difference delta1
  load w_app
}

neglect r0*a1/a against 1 "r0·a1/a dropped as small compared to unity (p. 174, before Eq. A.48)"
neglect r0*delta0/a against 1 if report_rows "the normal-force route brings r0·δ0/a beside unity; small as r0·a1/a is (Eq. A.45: the other dynamic terms are small)"
neglect i_w2*a1*delta0/a^2 against m_w if report_rows "the roll inertia reaches the lateral row through the normal forces; one of the dynamic terms of Eq. A.45 the report drops (p. 172)"
