# The near-rectilinear halo orbit (NRHO) of the Earth-Moon L2 southern family at the 9:2 synodic
# resonance: nine revolutions in two synodic months, T = 2/9 x 29.530588861 d (mean synodic
# month, Meeus, Astronomical Algorithms, 2nd ed., ch. 49) = 6.5624 d = 1.48045694 T* with the
# catalog's T* = 382981.289129055 s. Selected by its period, which is monotone along the family
# (x0 would do as well; z0 and the Jacobi constant take this orbit's values twice: add
# `occurrence: 2`). Perilune about 2,930 km from the Moon's centre.
name: earth-moon-l2-nrho
problem: periodic_orbit
system: earth-moon
family: halo
libration_point: L2
branch: southern
period_nd: 1.48045694370447
samples: 2000
