# The 11 DOF model's sets (Table 4.1 and Chapter 4's truck types), built on
# blocks/table_4_1_truck.inc, which the including model includes first.

# The nominal model: Table 4.1's truck under its pseudo car body.
set mft : table_4_1_truck "Table 4.1, pp. 83-84" {
  m_c       = 551.0     slug
  i_c3      = 6500.0    slug*ft^2
  h         = 2.994     ft
}

set mft_dampers_swapped : mft "Table 4.1 with the two unlabelled yaw dampers the other way round (hypothesis)" {
  d_psi_cp  = 9318      lb*ft*s/rad
  d_theta_w = 2409      lb*ft*s/rad
}

set rbt : mft "roller bearing truck, p. 96: primary stiffnesses 100 × nominal, nominal warp" {
  k_xp      = 2.9e7     lb/ft
  k_zp      = 3.8e7     lb/ft
}

set pbt : mft "plain bearing truck, p. 96: k_ZP 100 × nominal, k_XP = 0, D_XP = 4.5e4 lb·s/ft" {
  k_zp      = 3.8e7     lb/ft
  k_xp      = 0.0       lb/ft
  d_xp      = 4.5e4     lb*s/ft
}

set pt : mft "passenger truck, p. 96: nominal primary, warp stiffness 1e4 × nominal" {
  k_theta_w = 4.011e10  lb*ft/rad
}

set rigid : mft "rigid truck, p. 95: stiff primary (100 × nominal, as the RBT) and warp (1e4 × nominal, as the PT)" {
  k_xp      = 2.9e7     lb/ft
  k_zp      = 3.8e7     lb/ft
  k_theta_w = 4.011e10  lb*ft/rad
}

set rigid_k_cp : rigid "rigid truck with a stiff centre plate, p. 95: k_θCP = 2.666e5 lb·ft/rad" {
  k_psi_cp  = 2.666e5   lb*ft/rad
}

# Table 4.3 (report p. 106), CHANGES TO 11 DOF MODEL NOMINAL DESIGN PARAMETERS FOR
# WHEELSET INTERCONNECTION. The study varies k_XL and k_θL (Figure 4.13); they stay
# at Table 4.1's zero here.
set interconnected : mft "Table 4.3, p. 106 (changes to Table 4.1)" {
  m_w       = 92.13     slug
  i_w2      = 539.43    slug*ft^2
  k_zp      = 72000     lb/ft
  k_ax      = 2.26e9    lb*ft/rad
  w_app     = 13195     lb
}
