# A general truck (blocks/truck.inc) with its two wheelsets
# (blocks/truck_wheelset.inc), their interconnection (blocks/interconnection.inc)
# and spring groups of height h_SP with fixed ends (blocks/spring_group_roll.inc),
# under a car body: the block the complete vehicle instantiates front and rear.
#
# Include with the truck's bodies TF, SFL, SFR, BO; the car body CB with the
# bolster's offset BY, BZ and the body's yaw CBYAW; CARRIED (the mass the
# spring groups carry); the truck coordinates XT, PSIT, PSIW; and for each
# wheelset its bodies (W1, W1L, W1R; W2, W2L, W2R) and coordinates (X1, PSI1,
# B1; X2, PSI2, B2; B1 = B2 = 0 for rigid axles).

include "truck.inc" with TF = TF, SFL = SFL, SFR = SFR, BO = BO, CB = CB, BY = BY, BZ = BZ, CARRIED = CARRIED, SPH = h_sp, CBYAW = CBYAW, XT = XT, PSIT = PSIT, PSIW = PSIW, XW1A = "X1 + XT + l*PSIT", XW2A = "X2 + XT - l*PSIT"
include "truck_wheelset.inc" with WS = W1, WL = W1L, WR = W1R, XREL = X1, PSIREL = PSI1, BETA = B1, END = l, SFL = SFL, SFR = SFR, XT = XT, PSIT = PSIT, PSIW = PSIW
include "truck_wheelset.inc" with WS = W2, WL = W2L, WR = W2R, XREL = X2, PSIREL = PSI2, BETA = B2, END = "-l", SFL = SFL, SFR = SFR, XT = XT, PSIT = PSIT, PSIW = PSIW
include "interconnection.inc" with W1 = W1, W2 = W2
include "spring_group_roll.inc" with BO = BO, TF = TF
