# The general truck block of Chapter 4 (Figures 4.1-4.3, Appendix B): a truck
# frame of two sideframes that move together laterally and in yaw and can warp
# (a parallelogram in plan view), and a bolster on the car body that yaws with
# the lines through the sideframe ends. Secondary spring groups of height SPH
# join bolster and sideframes (zero height with guided ends in Chapter 4; finite
# height with fixed ends in Chapter 5, Chapter 2 pp. 39-40); the warp and the
# centre plate resist yaw.
#
# Include with:
#   TF, SFL, SFR, BO   names of the truck frame and its two sideframes, and the bolster
#   CB                 the car body the bolster rides on; BY, BZ the bolster's vertical
#                      and longitudinal offset from that body's origin
#   CARRIED            the mass the two spring groups carry (car body share and bolster)
#   SPH                height of the secondary spring groups (0: zero height, Chapter 4)
#   CBYAW              the yaw of the car body the bolster rides on (0 for the pseudo car body)
#   XT, PSIT, PSIW     truck lateral, yaw and warp coordinates
#   XW1A, XW2A         absolute lateral displacements of the front and rear wheelsets

# The truck frame: lateral x_T and yaw ψ_T are those of the sideframes; it rolls
# as the wheelsets under the sideframe ends roll (φ = a1 x/a each, averaged).
# That roll reaches the vertical secondary springs; the report neglects its
# reaction on the wheelsets (the roll moment M_sz of Eq. A.52).
body TF {
  motion lateral = XT
  motion yaw = PSIT
  motion roll = a1/(2*a)*(XW1A + XW2A)
  equation roll = 0 if report_rows
}

# Warp: the sideframes shift longitudinally, the lines through their ends turning
# by ψ_W relative to the sideframes.
body SFL on TF at (d, 0, 0) {
  mass m_s
  inertia yaw i_s2
  motion longitudinal = -d*PSIW
}

body SFR on TF at (-d, 0, 0) {
  mass m_s
  inertia yaw i_s2
  motion longitudinal = d*PSIW
}

# The bolster moves laterally and rolls with the car body, at the level of the
# secondary springs; it stays parallel to the lines through the sideframe ends.
body BO on CB at (0, BY, BZ) {
  mass m_b
  inertia yaw i_b2
  inertia roll i_b3
  weight m_b*g
  motion yaw = PSIT + PSIW - CBYAW
}

# Spring groups of height SPH stand on the sideframes and carry the bolster.
# Their lateral deflection is the displacement "across the spring group" (p. 40):
# the group's top is fixed to the bolster and turns with it, so the deflection is
# that of the bolster carried rigidly down to the spring seat, SPH below it,
# against the seat. The seat does not roll: "roll motions of the sideframes are
# neglected" (p. 40; the truck frame's roll reaches only the vertical springs).
# This is the lever h + h_SP of Table C.1's car-body rows (k19,22, k22,22, ...).
element secondary_lateral {
  direction lateral
  between BO at (d, -SPH, 0) and TF at (d, 0, 0)
  spring k_x
  damper d_x
  pair
}

# The vertical spring groups carry the car body and the bolster.
element secondary_vertical {
  direction vertical
  between BO at (d, 0, 0) and TF at (d, 0, 0)
  spring k_y
  damper d_y
  preload CARRIED*g/2
  pair
}

element warp {
  direction yaw
  between BO and TF
  spring k_theta_w
  damper d_theta_w
}

element centre_plate {
  direction yaw
  between BO and CB
  spring k_psi_cp
  damper d_psi_cp
}
