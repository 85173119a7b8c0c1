# Secondary spring groups of finite height with fixed ends (Chapter 2, p. 39):
# the pure moment across each group from the relative roll of bolster and
# sideframes. Include with BO and TF.

element spring_group_roll {
  direction roll
  between BO and TF
  spring k_sp
  damper d_sp
  count 2
}
