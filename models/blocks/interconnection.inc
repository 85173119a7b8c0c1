# Wheelset interconnection (Figure 4.12): a shear spring between the wheelsets'
# arms at the truck centre, and a bending spring and damper on their relative
# yaw. Chapter 4's truck has it, and Chapter 5's trucks are "identical to the one
# considered in Chapter 4" (p. 116; Table C.1 prints its terms in both trucks).
# Include with W1, W2: the truck's front and rear wheelsets.

element interconnection_shear {
  direction lateral
  between W1 at (0, 0, -l) and W2 at (0, 0, l)
  spring k_xl
}

element interconnection_bending {
  direction yaw
  between W1 and W2
  spring k_theta_l
  damper d_theta_l
}
