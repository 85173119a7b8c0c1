# The wheelset block of Appendix A: a wheelset body, its two wheels rolling at
# Ω = V/r0, the axle's torsion spring and the wheel/rail contact.
include "wheelset_parameters.inc"

block wheelset "a wheelset (Appendix A): two wheels rolling at Ω = V/r0 on a torsionally flexible axle, with its wheel/rail contact" {
  input x "the wheelset's absolute lateral displacement (ft)"
  input psi "the wheelset's absolute yaw (rad)"
  input x_row = x "the rows that hold the wheelset's lateral equation in the report's rows (Appendix A: x; in a truck the relative coordinate, p. 80)"
  input psi_row = psi "the rows that hold its yaw equation in the report's rows"
  input beta = 0 "the axle torsion β = β_L - β_R (a coordinate), 0 for a rigid axle"
  input beta_row = beta "the row that holds the torsion equation in the report's rows"
  input body rails = track "the rails the wheels roll on: `track` (rigid, the report's), or a body that moves laterally and rolls (flexible track, Wickens [5])"
  input position = 0 "the wheelset's longitudinal position in the vehicle (ft, forward): where the track's irregularities reach it"
  parameters m_w, i_w1, i_w2, a, r0, a1, delta0, delta1, k_ax, d_ax, f11, f12, f22, f33, lambda1, w_app, k_fl, g_fl, mu

  body self {
    mass m_w
    inertia yaw i_w2
    inertia roll i_w2
    motion lateral = x
    motion yaw = psi
    # The wheelset rolls as it moves laterally on the rails (Eq. A.47), and with
    # the rails where they roll.
    motion roll = a1/a*(x - rails.lateral) + rails.roll
    equation lateral = x_row if report_rows
    equation yaw = psi_row if report_rows
    # Newton-Euler: the roll equation fixes N_L - N_R (A.42, A.43), whose lateral
    # components through δ0 enter the lateral equation (A.45): the roll equation
    # enters the lateral row with weight δ0/a, not with the kinematic a1/a. On
    # flexible track the same normal forces roll the rails the other way: the
    # roll equation enters the rails' roll row too.
    equation roll = delta0/a*x_row + rails.roll if report_rows
  }

  # The wheels share the wheelset's motion and spin at Ω = V/r0; the torsion is
  # antisymmetric, β_L = -β_R = β/2 (p. 50), and the mean spin perturbation is
  # zero by symmetry (Eq. A.33).
  body wheel_l on self at (a, 0, 0) {
    inertia spin i_w1/2
    spin_rate V/r0
    motion spin = beta/2
    # The report's torsion row is the left wheel equation minus the right (A.40).
    equation spin = beta_row if report_rows
    # Hypothesis c21_delta1: the gyroscopic yaw moment of the rolling wheels sees a
    # roll of Δ1 x/a instead of a1 x/a; the wheels' roll equation weights stay the wheelset's.
    motion roll = (delta1 - a1)/a*x if c21_delta1
    equation roll = 0 if c21_delta1
  }

  body wheel_r on self at (-a, 0, 0) {
    inertia spin i_w1/2
    spin_rate V/r0
    motion spin = -beta/2
    equation spin = -beta_row if report_rows
    motion roll = (delta1 - a1)/a*x if c21_delta1
    equation roll = 0 if c21_delta1
  }

  element axle_torsion {
    direction spin
    between wheel_l and wheel_r
    spring k_ax
    damper d_ax
  }

  contact self {
    wheels wheel_l wheel_r
    rails rails
    gauge a
    radius r0
    creep f11, f12, f22, f33
    conicity lambda1
    contact_angle_difference delta1
    load w_app
    position position
    saturation mu if nonlinear
  }

  # Flange contact (option `nonlinear`): beyond the flangeway clearance the
  # rail pushes the wheelset back with its lateral stiffness (Law [6]'s
  # deadband spring); no force within it, so the linear models are unchanged.
  element flange if nonlinear {
    direction lateral
    between self and rails
    spring k_fl
    clearance g_fl
  }

  output rail_force_left = rail_force lateral left of self "lateral force of the left rail on the left wheel (creep and normal load)"
  output rail_force_right = rail_force lateral right of self "lateral force of the right rail on the right wheel (creep and normal load)"
}
