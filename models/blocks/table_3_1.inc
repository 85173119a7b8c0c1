# The nominal wheelset of Chapter 3.

# Table 3.1 (report p. 51), NOMINAL DESIGN PARAMETERS FOR WHEELSET MODEL. The
# OCR lost the symbol column; each value is assigned by its unit, its SI twin and
# the order of the table (left column: m_W, I_W1, I_W2, a, r0, two lengths, k_XP,
# k_ψ, k_AX, V; right column: D_XP, D_ψ, D_AX, Δ1, δ0, a1, λ1, f11, f12, f22, f33,
# W_APP). I_W1 = 100 and I_W2 = 348 slug·ft² follow the table's order and the
# physics (a wheelset's spin inertia is well below its yaw inertia). The table
# also lists 4.5 ft (1.372 m) and 0.5 ft (0.152 m) whose symbols are lost; no
# equation of Appendix A uses a third length, so they enter no model here. Its
# last entry, 415 fps (126.5 m/s), is a speed: see `railstab reproduce`.
set table_3_1 "Table 3.1, p. 51" {
  m_w     = 62.5    slug
  i_w1    = 100     slug*ft^2
  i_w2    = 348     slug*ft^2
  a       = 2.5     ft
  r0      = 1.33    ft
  k_xp    = 5.0e4   lb/ft
  d_xp    = 0       lb*s/ft
  k_psi   = 1.25e6  lb*ft/rad
  d_psi   = 0       lb*ft*s/rad
  k_ax    = 2.26e6  lb*ft/rad      "Table 3.1, p. 51 (kAX0 of Figures 3.3-3.10)"
  d_ax    = 0       lb*ft*s/rad
  lambda1 = 0.05
  delta0  = 0.05
  delta1  = 0.0
  a1      = 0.05
  f11     = 2.49e6  lb
  f12     = 2.05e4  lb*ft
  f22     = 258.0   lb*ft^2
  f33     = 2.75e6  lb
  w_app   = 10000   lb
}
