# One half of the flexible car body (Chapter 5): its centroid at ZH = ±L/2 from the
# car's centre, h_CG - h above the car body reference line (the line through the
# centre plates at hinge height h). The half yaws with the reference line and,
# for lateral bending, turns by ∓ψ_FLEX about its centre plate, so the centre
# plates stay on the line and both centroids move b0 ψ_FLEX sideways; it rolls
# by PHI about the line. Include with HB (name), ZH, SIGN (+1 front, -1 rear),
# XR, PSIR, PSIF, PHI (the car body's coordinates).

body HB {
  mass m_c/2
  inertia yaw i_c2/2 - m_c*l_car^2/8
  inertia roll i_c3/2
  motion lateral = XR + ZH*PSIR + b0*PSIF + (h - h_cg)*PHI
  motion yaw = PSIR - SIGN*PSIF
  motion roll = PHI
}
