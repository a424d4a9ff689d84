# Periodic channels driven by a pressure gradient or a constant mass flow (exact Poiseuille, bulk
# velocity held), the kinetic-energy budget on a periodic box, and the reduced Taylor-Green Re 1600
# case (32^3 to t = 2, through the case file and the run layer) against the 512^3 spectral DNS; the
# reduced turbulent channels (wall-resolved and wall-modelled: the force balances the wall stress).
vehaero_add_test(test_les_benchmarks SOURCES test_periodic_driving.cpp test_tgv_case.cpp test_channel_cases.cpp LABELS benchmark)
