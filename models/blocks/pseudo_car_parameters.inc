# The pseudo car body of Chapter 4 (Appendix B): the share of the car body one
# truck carries, moving laterally and rolling with the bolster.

parameter m_c       "m_C"    slug         "car body mass carried by the truck (pseudo car body)"
parameter i_c3      "I_C3"   slug*ft^2    "car body roll moment of inertia about its centroid"
parameter h         "h"      ft           "height of the car body centroid above the secondary springs"

# The axle load is a parameter, as the report prints it; its consistency with the
# masses it carries is checked (`railstab params` warns beyond 1 %).
check w_app = m_w*g + (m_c + m_b + 2*m_s)*g/2 within 0.01 "W_APP = m_W g + W'_APP (Appendix A, p. 172): each axle carries its wheelset and half the truck's share of the car body, the bolster and the sideframes"
