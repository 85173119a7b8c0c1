# A rigid car body on two trucks (the 9 and 17 DOF vehicles): the line through
# the centre plates at hinge height h moves laterally (x_rig), yaws (psi_rig)
# and the body rolls about it (phi_c); the centroid is h_CG - h above the line.

body car_body {
  mass m_c
  inertia yaw i_c2
  inertia roll i_c3
  motion lateral = x_rig + (h - h_cg)*phi_c
  motion yaw = psi_rig
  motion roll = phi_c
}
