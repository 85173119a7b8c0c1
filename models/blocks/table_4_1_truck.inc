# Table 4.1 (report pp. 83-84), NOMINAL DESIGN PARAMETERS FOR ELEVEN
# DEGREE-OF-FREEDOM (11 DOF) MODEL: the modified freight truck (MFT), a 70 ton
# ASF Ride Control truck with a LIMRV-like primary suspension under a light
# L & N 80 ton hopper car; and the truck types of Chapter 4 as changes to it.
#
# The OCR kept most symbols. The suspension table pairs a left column
# (k_XP, k_ZP, k_AX, k_X, k_Y, k_θCP, k_θW, k_XL) with a right column printed
# 0.0 lb·ft/rad, 0.0 lb·s/ft, 0.0 lb·s/ft, 0.0 ft·lb·s/rad, 1.2645e4 lb·s/ft
# (D_X), 7587 lb·s/ft (D_Y), 2409 ft·lb·s/rad, 9318 ft·lb·s/rad, whose symbols
# were lost except D_X and D_Y. By unit and order they are k_θL, D_XP, D_ZP,
# D_AX, D_X, D_Y and two yaw dampers. Those two are assigned in the order the
# left column gives the matching stiffnesses (k_θCP before k_θW): 2409 to the
# centre plate (D_ψCP) and 9318 to the warp (D_θW); friction wedges damp warp
# more than a dry centre plate damps yaw. The swapped assignment is the set
# `mft_dampers_swapped`. The swapped assignment is the set `mft_dampers_swapped`. The table
# prints no bending damping D_θL: 0 (no interconnection in Table 4.1).
# g is not printed: standard gravity. The table's W_APP = 12,695 lb is the
# wheelset weight plus half the sprung weight of one truck ((m_C + m_B + 2 m_S) g/2
# + m_W g = 12,681 lb), as Appendix A defines it.
set table_4_1_truck partial "Table 4.1, pp. 83-84" {
  m_w       = 76.6      slug
  i_w1      = 53.1      slug*ft^2
  i_w2      = 448.5     slug*ft^2
  m_s       = 24.0      slug
  i_s2      = 77.6      slug*ft^2
  m_b       = 36.1      slug
  i_b2      = 178.6     slug*ft^2
  i_b3      = 178.6     slug*ft^2
  l         = 2.8       ft
  d         = 3.25      ft
  r0        = 1.375     ft
  a         = 2.46      ft
  g         = 32.174    ft/s^2        "standard gravity (not printed in the report)"
  f11       = 994670    lb
  f12       = 4607      lb*ft
  f22       = 77.5      lb*ft^2
  f33       = 1.153e6   lb
  delta1    = 0.0
  delta0    = 0.05
  a1        = 0.05
  lambda1   = 0.05
  k_xp      = 2.9e5     lb/ft
  d_xp      = 0.0       lb*s/ft
  k_zp      = 3.8e5     lb/ft
  d_zp      = 0.0       lb*s/ft
  k_ax      = 2.26e6    lb*ft/rad
  d_ax      = 0.0       lb*ft*s/rad
  k_x       = 24000     lb/ft
  d_x       = 1.2645e4  lb*s/ft
  k_y       = 2.658e5   lb/ft
  d_y       = 7587      lb*s/ft
  k_psi_cp  = 50.0      lb*ft/rad
  d_psi_cp  = 2409      lb*ft*s/rad   "Table 4.1, p. 84 (symbol lost; assigned by order: models/blocks/table_4_1.inc)"
  k_theta_w = 4.011e6   lb*ft/rad
  d_theta_w = 9318      lb*ft*s/rad   "Table 4.1, p. 84 (symbol lost; assigned by order: models/blocks/table_4_1.inc)"
  k_xl      = 0.0       lb/ft
  k_theta_l = 0.0       lb*ft/rad
  d_theta_l = 0.0       lb*ft*s/rad   "not printed in Table 4.1: no interconnection"
  w_app     = 12695     lb
}
