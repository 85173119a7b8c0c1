# A wheelset hung directly from the car body (a wagon without trucks): lateral,
# longitudinal and vertical springs and dampers at each journal, the vertical
# ones carrying a quarter of the car body. Include with WS (the wheelset) and
# END (its longitudinal position, l or -l); the car body is `car_body`, its
# centroid h_CG above the axle.

element axle_lateral {
  direction lateral
  between WS at (d, 0, 0) and car_body at (d, -h_cg, END)
  spring k_xp
  damper d_xp
  pair
}

element axle_longitudinal {
  direction longitudinal
  between WS at (d, 0, 0) and car_body at (d, -h_cg, END)
  spring k_zp
  damper d_zp
  pair
}

element axle_vertical {
  direction vertical
  between car_body at (d, -h_cg, END) and WS at (d, 0, 0)
  spring k_y
  damper d_y
  preload m_c*g/4
  pair
}
