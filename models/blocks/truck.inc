# The general truck of Chapter 4 (Figures 4.1-4.3, Appendix B).
include "truck_parameters.inc"

block truck "the general truck of Chapter 4 (Figures 4.1-4.3, Appendix B): a truck frame of two sideframes that move together laterally and in yaw and can warp (a parallelogram in plan view), and a bolster on the car body that yaws with the lines through the sideframe ends; secondary spring groups of height spring_height join bolster and sideframes (zero height with guided ends in Chapter 4; finite height with fixed ends in Chapter 5, Chapter 2 pp. 39-40); the warp and the centre plate resist yaw" {
  input body car_body "the car body the bolster rides on"
  input bolster_y "the bolster's vertical offset from the car body's origin (ft)"
  input bolster_z "the bolster's longitudinal offset from the car body's origin (ft)"
  input carried "the mass the two spring groups carry: the car body's share and the bolster (slug)"
  input spring_height = 0 "the height of the secondary spring groups (ft; 0: zero height, Chapter 4)"
  input x "the truck (sideframe) lateral displacement (a coordinate)"
  input psi "the truck (sideframe) yaw (a coordinate)"
  input warp "the truck warp ψ_W: the lines through the sideframe ends turn by it relative to the sideframes (a coordinate)"
  input list wheelsets "the truck's wheelsets, front to rear: the frame rolls as they do"
  input rocking = 0 "the car body's roll relative to the bolster, rocking on the centre plate (a coordinate; 0: the bolster rolls with the car body, as the report assumes, Chapter 2 p. 41)"
  parameters m_s, i_s2, m_b, i_b2, i_b3, d, g, k_x, d_x, k_y, d_y, k_theta_w, d_theta_w, k_psi_cp, d_psi_cp, k_rock, d_rock, a_wx, a_wy, a_ww, f_w

  # The truck frame: lateral x_T and yaw ψ_T are those of the sideframes; it rolls
  # as the wheelsets under the sideframe ends roll (their mean). That roll reaches
  # the vertical secondary springs; the report neglects its reaction on the
  # wheelsets (the roll moment M_sz of Eq. A.52).
  body frame {
    motion lateral = x
    motion yaw = psi
    motion roll = mean(wheelsets.roll)
    equation roll = 0 if report_rows
  }

  # Warp: the sideframes shift longitudinally, the lines through their ends turning
  # by ψ_W relative to the sideframes.
  body sideframe_l on frame at (d, 0, 0) {
    mass m_s
    inertia yaw i_s2
    motion longitudinal = -d*warp
  }

  body sideframe_r on frame at (-d, 0, 0) {
    mass m_s
    inertia yaw i_s2
    motion longitudinal = d*warp
  }

  # The bolster moves laterally and rolls with the car body, at the level of the
  # secondary springs; it stays parallel to the lines through the sideframe ends
  # (its yaw is the truck's yaw and warp, whatever the car body's). Where the car
  # body rocks on it, the bolster rolls less than the car body by the rocking
  # angle, about its origin: the centre plate.
  body bolster on car_body at (0, bolster_y, bolster_z) {
    mass m_b
    inertia yaw i_b2
    inertia roll i_b3
    weight m_b*g
    motion yaw = psi + warp - car_body.yaw
    motion roll = -rocking
  }

  # Spring groups of height spring_height stand on the sideframes and carry the
  # bolster. Their lateral deflection is the displacement "across the spring group"
  # (p. 40): the group's top is fixed to the bolster and turns with it, so the
  # deflection is that of the bolster carried rigidly down to the spring seat,
  # spring_height below it, against the seat. The seat does not roll: "roll motions
  # of the sideframes are neglected" (p. 40; the truck frame's roll reaches only the
  # vertical springs). This is the lever h + h_SP of Table C.1's car-body rows
  # (k19,22, k22,22, ...).
  element secondary_lateral {
    direction lateral
    between bolster at (d, -spring_height, 0) and frame at (d, 0, 0)
    spring k_x
    damper d_x if not nonlinear
    # The friction wedges (option `nonlinear`): Coulomb friction equivalent to D_X.
    friction damping d_x at a_wx, f_w if nonlinear
    pair
  }

  # The vertical spring groups carry the car body and the bolster.
  element secondary_vertical {
    direction vertical
    between bolster at (d, 0, 0) and frame at (d, 0, 0)
    spring k_y
    damper d_y if not nonlinear
    friction damping d_y at a_wy, f_w if nonlinear
    preload carried*g/2
    pair
  }

  element warp {
    direction yaw
    between bolster and frame
    spring k_theta_w
    damper d_theta_w if not nonlinear
    friction damping d_theta_w at a_ww, f_w if nonlinear
  }

  element centre_plate {
    direction yaw
    between bolster and car_body
    spring k_psi_cp
    damper d_psi_cp
  }

  # The centre plate and side bearings resist the car body's rocking on the
  # bolster (nothing where the bolster rolls with the car body).
  element rocking {
    direction roll
    between car_body and bolster
    spring k_rock
    damper d_rock
  }
}
