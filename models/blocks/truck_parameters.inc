# Parameters of the general truck block (Chapter 4, Appendix B), report symbols in
# snake case. Included once, after blocks/wheelset_parameters.inc.

parameter m_s       "m_S"    slug         "mass of one sideframe"
parameter i_s2      "I_S2"   slug*ft^2    "yaw moment of inertia of one sideframe"
parameter m_b       "m_B"    slug         "bolster mass"
parameter i_b2      "I_B2"   slug*ft^2    "bolster yaw moment of inertia"
parameter i_b3      "I_B3"   slug*ft^2    "bolster roll moment of inertia"
parameter l         "ℓ"      ft           "half the truck wheelbase"
parameter d         "d"      ft           "half the lateral distance between the sideframes (and the primary and secondary springs)"
parameter g         "g"      ft/s^2       "acceleration of gravity"
gravity g
parameter k_zp      "k_ZP"   lb/ft        "longitudinal primary stiffness, per journal"
parameter d_zp      "D_ZP"   lb*s/ft      "longitudinal primary damping, per journal"
parameter k_x       "k_X"    lb/ft        "lateral secondary stiffness, per spring group"
parameter d_x       "D_X"    lb*s/ft      "lateral secondary damping, per spring group"
parameter k_y       "k_Y"    lb/ft        "vertical secondary stiffness, per spring group"
parameter d_y       "D_Y"    lb*s/ft      "vertical secondary damping, per spring group"
parameter k_theta_w "k_θW"   lb*ft/rad    "truck warp stiffness"
parameter d_theta_w "D_θW"   lb*ft*s/rad  "truck warp damping"
parameter k_psi_cp  "k_ψCP"  lb*ft/rad    "centre-plate yaw stiffness"
parameter d_psi_cp  "D_ψCP"  lb*ft*s/rad  "centre-plate yaw damping"
parameter k_xl      "k_XL"   lb/ft        "wheelset interconnection shear stiffness"
parameter k_theta_l "k_θL"   lb*ft/rad    "wheelset interconnection bending stiffness"
parameter d_theta_l "D_θL"   lb*ft*s/rad  "wheelset interconnection bending damping"
parameter k_rock    "k_ROCK" lb*ft/rad    "car body rocking stiffness on one truck: centre plate and side bearings (roll of the car body relative to the bolster)"
parameter d_rock    "D_ROCK" lb*ft*s/rad  "car body rocking damping on one truck"

# Friction wedges (option `nonlinear`): the report's D_X, D_Y, D_θW are
# "equivalent viscous" dampings for which one must "judiciously guess an
# amplitude and frequency" (Chapter 2, p. 33; Den Hartog [27]). The wedges'
# Coulomb force is the one that dissipates per cycle what D does at that
# amplitude A and frequency f: F = (π/4)·2πf·A·D.
parameter a_wx    "A_WX"   ft    "amplitude at which the lateral wedge friction equals D_X (nonlinear variant)"
parameter a_wy    "A_WY"   ft    "amplitude at which the vertical wedge friction equals D_Y (nonlinear variant)"
parameter a_ww    "A_WW"   rad   "amplitude at which the warp friction equals D_θW (nonlinear variant)"
parameter f_w     "f_W"    1/s   "frequency (Hz) at which the wedge frictions equal D_X, D_Y, D_θW (nonlinear variant)"
default a_wx = 0.25  in  "assumption: a quarter inch of lateral motion across the spring group (not the report)"
default a_wy = 0.25  in  "assumption: a quarter inch of vertical motion (not the report)"
default a_ww = 0.005 rad "assumption: 5 mrad of warp (not the report)"
default f_w  = 2     1/s "assumption: about the hunting frequencies of the Chapter 4 trucks at their linear critical speeds (1.5-2.0 Hz: railstab critical half_car_11dof; not the report)"
