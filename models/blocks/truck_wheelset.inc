# A wheelset in the general truck (Chapter 4): the wheelset block with lateral
# and yaw displacements relative to the instantaneous truck centreline (p. 80),
# and the primary suspension to the sideframe ends, lateral (k_XP, D_XP) and
# longitudinal (k_ZP, D_ZP) at each journal.
#
# Include with:
#   WS, WL, WR       the wheelset and its wheels
#   XREL, PSIREL     the wheelset's lateral and yaw coordinates (relative to the truck)
#   BETA             its axle torsion coordinate
#   END              the axle's longitudinal position in the truck (l or -l)
#   SFL, SFR, XT, PSIT, PSIW   the truck's sideframes and coordinates

include "wheelset.inc" with WS = WS, WL = WL, WR = WR, X = "XREL + XT + END*PSIT", PSI = "PSIREL + PSIT + PSIW", XROW = XREL, PSIROW = PSIREL, BETA = BETA, BETAROW = BETA

element primary_lateral_left {
  direction lateral
  between WS at (d, 0, 0) and SFL at (0, 0, END)
  spring k_xp
  damper d_xp
}

element primary_lateral_right {
  direction lateral
  between WS at (-d, 0, 0) and SFR at (0, 0, END)
  spring k_xp
  damper d_xp
}

element primary_longitudinal_left {
  direction longitudinal
  between WS at (d, 0, 0) and SFL at (0, 0, END)
  spring k_zp
  damper d_zp
}

element primary_longitudinal_right {
  direction longitudinal
  between WS at (-d, 0, 0) and SFR at (0, 0, END)
  spring k_zp
  damper d_zp
}
