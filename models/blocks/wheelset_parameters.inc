# Parameters of the wheelset block (report symbols in snake case, Appendix A).
# Included once by every model that has a wheelset.

parameter m_w     "m_W"   slug         "wheelset mass"
parameter i_w1    "I_W1"  slug*ft^2    "wheelset moment of inertia about the axle (spin); each wheel carries half"
parameter i_w2    "I_W2"  slug*ft^2    "wheelset moment of inertia about a diameter (yaw and roll)"
parameter a       "a"     ft           "half the distance between the wheel/rail contact points"
parameter r0      "r0"    ft           "centred rolling radius"
parameter k_xp    "k_XP"  lb/ft        "lateral suspension stiffness, per side"
parameter d_xp    "D_XP"  lb*s/ft      "lateral suspension damping, per side"
parameter k_ax    "k_AX"  lb*ft/rad    "axle torsional stiffness"
parameter d_ax    "D_AX"  lb*ft*s/rad  "axle torsional damping"
parameter lambda1 "λ1"    1            "effective conicity: r_L = r0 + λ1 x"
parameter delta0  "δ0"    1            "centred contact angle"
parameter delta1  "Δ1"    1            "contact-angle-difference coefficient: δ_L = δ0 + Δ1 x/a"
parameter a1      "a1"    1            "roll coefficient: φ = a1 x/a"
parameter f11     "f11"   lb           "lateral creep coefficient, per wheel"
parameter f12     "f12"   lb*ft        "lateral/spin creep coefficient, per wheel"
parameter f22     "f22"   lb*ft^2      "spin creep coefficient, per wheel"
parameter f33     "f33"   lb           "longitudinal creep coefficient, per wheel"
parameter w_app   "W_APP" lb           "axle load carried by the wheelset (applied load plus wheelset weight, p. 172)"

# The nonlinear wheelset (option `nonlinear`; not in the report, whose models
# are linear): flange contact as a deadband spring and saturating creep.
parameter k_fl    "k_FL"  lb/ft        "flange contact stiffness: the rail's lateral stiffness once the flange touches (nonlinear variant)"
parameter g_fl    "g_FL"  ft           "flangeway clearance: the wheelset's lateral travel from centre to flange contact (nonlinear variant)"
parameter mu      "μ"     1            "wheel/rail friction coefficient: the creep forces saturate at μ W_APP/2 per wheel (nonlinear variant)"
default k_fl = 1.823e7 N/m "True and Kaas-Petersen, 8th IAVSD Symposium (1983), the flange force of Cooperrider's freight truck model (not the report)"
default g_fl = 0.0091  m   "True and Kaas-Petersen, 8th IAVSD Symposium (1983), the flangeway clearance of Cooperrider's freight truck model (not the report)"
default mu   = 0.3     1   "assumption: dry rail (not the report)"
