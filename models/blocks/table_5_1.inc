# Table 5.1 (report pp. 124-126), NOMINAL DESIGN PARAMETERS FOR COMPLETE VEHICLE
# MODEL: "changes and additions to the nominal design parameters for the 11 DOF
# model"; the rest is Table 4.1. The trucks are the nominal roller bearing
# configuration (k_XP 2.9e7 lb/ft, k_ZP 3.8e7 lb/ft) and the creep coefficients
# half of Kalker's (p. 120). Needs blocks/table_4_1.inc (set table_4_1_truck).
#
# Readings: m_C, I_C2, I_C3 are the whole car body's (the 11 DOF pseudo car body
# is half the empty hopper: 551 = 1102/2 slug, 6500 = 13,000/2 slug·ft²). The
# hopper's k_FLEX is printed once, 4.77e8 lb·ft/rad (6.46e8 N·m/rad), the other
# value is garbled; the car body's structure is the same empty and loaded, as for
# the flat car's 1.0e11 twice, so both hopper sets take it. The loaded hopper's
# D_FLEX reads 3.45e6 lb·ft·s/rad beside an SI twin of 4.68e5 N·m·s/rad, which is
# 3.45e5 lb·ft·s/rad; 3.45e5 is taken (the set hopper_loaded_new_dflex_3_45e6
# holds the other reading). The yaw dampers follow Table 4.1's assignment
# (the larger to the warp, D_θW; the smaller to the centre plate, D_ψCP).

set table_5_1_common partial : table_4_1_truck "Table 5.1, pp. 124-126 (with Table 4.1)" {
  k_xp      = 2.9e7     lb/ft
  k_zp      = 3.8e7     lb/ft
  k_sp      = 0.0       lb*ft/rad
  d_sp      = 0.0       lb*ft*s/rad
  delta1    = 0.0
  delta0    = 0.05
  a1        = 0.05
  lambda1   = 0.05
}

set hopper_empty_new : table_5_1_common "Table 5.1, pp. 124-126: L & N 80 ton open hopper car, empty, new wheels" {
  m_c       = 1102      slug
  i_c2      = 234000    slug*ft^2
  i_c3      = 13000     slug*ft^2
  h         = 2.994     ft
  h_cg      = 2.994     ft
  h_sp      = 0.824     ft
  b0        = 8.425     ft
  l_car     = 16.85     ft
  k_x       = 24000     lb/ft
  k_theta_w = 4.011e6   lb*ft/rad
  k_flex    = 4.77e8    lb*ft/rad
  k_tor     = 3.631e6   lb*ft/rad
  d_theta_w = 9318      lb*ft*s/rad
  d_psi_cp  = 2409      lb*ft*s/rad
  d_flex    = 1.73e5    lb*ft*s/rad
  d_tor     = 4346.0    lb*ft*s/rad
  f11       = 4.973e5   lb
  f12       = 2.30e3    lb*ft
  f22       = 38.75     lb*ft^2
  f33       = 5.763e5   lb
  w_app     = 12695     lb
}

set hopper_loaded_new : table_5_1_common "Table 5.1, pp. 124-126: L & N 80 ton open hopper car, loaded, new wheels" {
  m_c       = 6282      slug
  i_c2      = 1.07e6    slug*ft^2
  i_c3      = 87700     slug*ft^2
  h         = 4.620     ft
  h_cg      = 4.620     ft
  h_sp      = 0.667     ft
  b0        = 8.425     ft
  l_car     = 16.85     ft
  k_x       = 1.103e5   lb/ft
  k_theta_w = 4.61e6    lb*ft/rad
  k_flex    = 4.77e8    lb*ft/rad
  k_tor     = 2.07e7    lb*ft/rad
  d_theta_w = 44660     lb*ft*s/rad
  d_psi_cp  = 13733     lb*ft*s/rad
  d_flex    = 3.45e5    lb*ft*s/rad
  d_tor     = 26900.0   lb*ft*s/rad
  f11       = 1.60e6    lb
  f12       = 1.556e4   lb*ft
  f22       = 168.00    lb*ft^2
  f33       = 1.74e6    lb
  w_app     = 54394     lb
}

set hopper_loaded_new_dflex_3_45e6 : hopper_loaded_new "Table 5.1: the loaded hopper's D_FLEX as its US-unit column prints it (3.45e6), against its SI twin" {
  d_flex    = 3.45e6    lb*ft*s/rad
}

# Heumann profiles (amplitude 0.3 in), hopper car only.
set hopper_empty_heumann : hopper_empty_new "Table 5.1, p. 126: hopper car, empty, Heumann wheel profiles (amplitude 0.3 in)" {
  delta1    = 0.12
  delta0    = 0.07
  a1        = 0.12
  lambda1   = 0.31
}

set hopper_loaded_heumann : hopper_loaded_new "Table 5.1, p. 126: hopper car, loaded, Heumann wheel profiles (amplitude 0.3 in)" {
  delta1    = 0.12
  delta0    = 0.07
  a1        = 0.12
  lambda1   = 0.31
}

set flat_empty_new : table_5_1_common "Table 5.1, pp. 124-126: ACF 70 ton 89 ft TOFC flat car, empty, new wheels" {
  m_c       = 1718      slug
  i_c2      = 1.146e6   slug*ft^2
  i_c3      = 117000    slug*ft^2
  h         = 0.0       ft
  h_cg      = 0.0       ft
  h_sp      = 0.805     ft
  b0        = 16.52     ft
  l_car     = 33.04     ft
  k_x       = 33132     lb/ft
  k_theta_w = 3.893e6   lb*ft/rad
  k_flex    = 1.0e11    lb*ft/rad
  k_tor     = 5.033e5   lb*ft/rad
  d_theta_w = 13060     lb*ft*s/rad
  d_psi_cp  = 3756      lb*ft*s/rad
  d_flex    = 5.204e6   lb*ft*s/rad
  d_tor     = 15350     lb*ft*s/rad
  f11       = 7.585e5   lb
  f12       = 5.051e3   lb*ft
  f22       = 37.4      lb*ft^2
  f33       = 8.196e5   lb
  w_app     = 17650     lb
}

set flat_loaded_new : table_5_1_common "Table 5.1, pp. 124-126: ACF 70 ton 89 ft TOFC flat car, loaded, new wheels" {
  m_c       = 6358      slug
  i_c2      = 4.24e6    slug*ft^2
  i_c3      = 312200    slug*ft^2
  h         = 0.0       ft
  h_cg      = 7.36      ft
  h_sp      = 0.665     ft
  b0        = 16.52     ft
  l_car     = 33.04     ft
  k_x       = 1.116e5   lb/ft
  k_theta_w = 4.610e6   lb*ft/rad
  k_flex    = 1.0e11    lb*ft/rad
  k_tor     = 5.033e6   lb*ft/rad
  d_theta_w = 45189     lb*ft*s/rad
  d_psi_cp  = 13898     lb*ft*s/rad
  d_flex    = 1.002e7   lb*ft*s/rad
  d_tor     = 36365     lb*ft*s/rad
  f11       = 1.617e6   lb
  f12       = 1.574e4   lb*ft
  f22       = 170.0     lb*ft^2
  f33       = 1.748e6   lb
  w_app     = 55000     lb
}

# Figure 5.10 (p. 141): the heavy flat car with its load placed differently, the
# same load throughout (the TOFC and COFC cars differ only in roll inertia and
# centroid height). Roll inertias as the figure prints them (3.12, 3.68, 1.80,
# 2.39 × 10^n slug·ft², the exponent lost; 10^5, since the uniformly loaded TOFC
# car is Table 5.1's loaded flat car, 3.122e5). Centroid heights: the text gives
# the range 2.43 to 9.27 ft above the hinge; the top-loaded TOFC car takes the
# highest and the bottom-loaded COFC car the lowest.
#
# The uniformly loaded COFC car's centroid height is not legible in this copy; it
# is reconstructed from the text's description of the loadings (p. 140: the same
# load in every case, "load density for cases 2 and 4 ... twice that for cases 1
# and 3"), in src/reconstruct.rs. Model: the loaded car is the empty car
# (flat_empty_new: 1718 slug, centroid 0 ft, roll inertia 1.17e5 slug·ft²) plus a
# load of 6358 − 1718 = 4640 slug, a uniform box of depth H and width w whose
# base is at height b; the uniform case fills the box, the bottom-loaded case its
# lower half at twice the density. The COFC car's three printed numbers
# (bottom-loaded 2.43 ft and 1.80e5, uniform 2.39e5) fix b, H and w: b = 0.80 ft,
# H = 10.14 ft, w = 10.07 ft (wider than an 8 ft container: the box stands for the
# load's distribution, not its outline; an 89 ft flat car's deck is about 10.5 ft
# wide), and the uniform car's centroid is then 2.43 + μH/4 = 4.28 ft
# (μ = 4640/6358). Test `chapter5::cofc_uniform_centroid_follows_from_the_printed_
# loadings` checks it. The same model fitted to the TOFC car (7.36 ft, 9.27 ft,
# 3.12e5) gives w = 8.09 ft (a highway trailer's width) and predicts the
# top-loaded inertia 3.55e5 against the printed 3.68e5 (−3.5 %), so it is close
# to, not the same as, the report's. With the TOFC load's width for the COFC car
# one printed inertia must be dropped: fitted to the uniform one the centroid is
# 4.49 ft (the bottom-loaded inertia then comes out 1.69e5, −6.4 %), fitted to the
# bottom-loaded one 5.29 ft (but the box's base then lies 0.6 ft below the hinge).
# So the value stands at 4.28 ft, with 4.49-5.3 ft as its alternatives; `railstab
# reproduce` shows what each gives.
set tofc_uniform : flat_loaded_new "Figure 5.10, p. 141: TOFC car uniformly loaded (Table 5.1's loaded flat car)" {
}

set tofc_top_loaded : flat_loaded_new "Figure 5.10, p. 141: TOFC car loaded in the top half only" {
  i_c3      = 3.68e5    slug*ft^2
  h_cg      = 9.27      ft
}

set cofc_uniform : flat_loaded_new "Figure 5.10, p. 141: COFC car uniformly loaded (roll inertia printed; centroid height reconstructed, see blocks/table_5_1.inc)" {
  i_c3      = 2.39e5    slug*ft^2
  h_cg      = 4.28      ft
}

set cofc_bottom_loaded : flat_loaded_new "Figure 5.10, p. 141: COFC car loaded in the bottom half only" {
  i_c3      = 1.80e5    slug*ft^2
  h_cg      = 2.43      ft
}
