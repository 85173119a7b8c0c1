# The flexible car body (Chapter 5) on two trucks with two wheelsets each: the
# blocks the 23 and 19 DOF vehicles share. Include with B1..B4, the four axle
# torsion coordinates (0 for rigid axles).

include "half_body.inc" with HB = half_front, ZH = "l_car/2", SIGN = 1, XR = x_rig, PSIR = psi_rig, PSIF = psi_flex, PHI = phi_cf
include "half_body.inc" with HB = half_rear, ZH = "-l_car/2", SIGN = "-1", XR = x_rig, PSIR = psi_rig, PSIF = psi_flex, PHI = phi_cr

# The hinge: lateral bending on the halves' relative yaw (2 ψ_FLEX), torsion on
# their relative roll, acting at the hinge height h on the reference line.
element car_body_bending {
  direction yaw
  between half_front and half_rear
  spring k_flex
  damper d_flex
}

element car_body_torsion {
  direction roll
  between half_front and half_rear
  spring k_tor
  damper d_tor
}

include "truck_with_wheelsets.inc" with TF = truck_frame1, SFL = sideframe1_l, SFR = sideframe1_r, BO = bolster1, CB = half_front, BY = "-h_cg", BZ = b0, CBYAW = "psi_rig - psi_flex", CARRIED = "m_c/2 + m_b", XT = x_t1, PSIT = psi_t1, PSIW = psi_wp1, W1 = wheelset1, W1L = wheel1_l, W1R = wheel1_r, X1 = x_w1, PSI1 = psi_w1, B1 = B1, W2 = wheelset2, W2L = wheel2_l, W2R = wheel2_r, X2 = x_w2, PSI2 = psi_w2, B2 = B2
include "truck_with_wheelsets.inc" with TF = truck_frame2, SFL = sideframe2_l, SFR = sideframe2_r, BO = bolster2, CB = half_rear, BY = "-h_cg", BZ = "-b0", CBYAW = "psi_rig + psi_flex", CARRIED = "m_c/2 + m_b", XT = x_t2, PSIT = psi_t2, PSIW = psi_wp2, W1 = wheelset3, W1L = wheel3_l, W1R = wheel3_r, X1 = x_w3, PSI1 = psi_w3, B1 = B3, W2 = wheelset4, W2L = wheel4_l, W2R = wheel4_r, X2 = x_w4, PSI2 = psi_w4, B2 = B4
