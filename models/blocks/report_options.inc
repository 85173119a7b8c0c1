# The report's modelling choices, as options of the derivation, and the variants
# derived with them switched. Included once by every model built from the
# wheelset block.

option report_rows "rows formed as the report forms them: the roll equation eliminated through the normal forces into the lateral row (Eqs. A.42-A.45), the torsion row the difference of the two wheel equations (A.38-A.40), the truck rows the sum of sideframe and bolster equations (p. 80)"
# The nonlinear vehicle (issue 16): what the report linearises, restored for
# simulation (`railstab simulate`); the linear analysis of the variant sees
# each law's linear stand-in, so its matrices are the report's.
option nonlinear off "the nonlinear vehicle for simulation: flange contact as a deadband spring (Law [6]), creep forces saturating at μ N (Shen, Hedrick and Elkins), and in a truck friction wedges in place of the equivalent viscous D_X, D_Y, D_θW (Chapter 2, p. 33)"
variant consistent off report_rows "Lagrange's equations in the same coordinates (virtual work with the kinematic maps)"

# A hypothesis about the report's own runs, off in the nominal models: see the
# wheel bodies in blocks/wheelset.inc and `railstab reproduce`.
option c21_delta1 off "hypothesis: the report's runs had Δ1 where Eq. A.49 and Table A.1 print a1 in c21 (the gyroscopic yaw moment of the rolling wheels); with Δ1 = 0 that moment vanishes"
variant c21_delta1 on c21_delta1 "the report's equations with Δ1 in place of a1 in c21 (hypothesis tested against Table 3.1's 415 fps)"

neglect r0*a1/a against 1 "r0·a1/a dropped as small compared to unity (p. 174, before Eq. A.48)"
neglect r0*delta0/a against 1 if report_rows "the normal-force route brings r0·δ0/a beside unity; small as r0·a1/a is (Eq. A.45: the other dynamic terms are small)"
neglect i_w2*a1*delta0/a^2 against m_w if report_rows "the roll inertia reaches the lateral row through the normal forces; one of the dynamic terms of Eq. A.45 the report drops (p. 172)"
