# The suspension of Chapter 3's wheelset to a rigid truck moving at speed V
# (the `track` frame): lateral springs and dampers on both sides, and a yaw spring
# and damper. Include with WS, the wheelset body.

element lateral_suspension {
  direction lateral
  between WS and track
  spring k_xp
  damper d_xp
  count 2
}

element yaw_suspension {
  direction yaw
  between WS and track
  spring k_psi
  damper d_psi
}
