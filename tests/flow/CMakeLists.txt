vehaero_add_test(test_pressure_poisson SOURCES test_pressure_poisson.cpp)
vehaero_add_test(test_pressure_distributed SOURCES test_pressure_distributed.cpp RANKS 1 2)
vehaero_add_test(test_flow SOURCES test_flow.cpp test_case_settings.cpp)
vehaero_add_test(test_flow_distributed SOURCES test_flow_distributed.cpp RANKS 1 2)
vehaero_add_test(test_flow_stability SOURCES test_flow_stability.cpp)

# The von Neumann analysis behind the default Courant number (benchmarks/time_step/von_neumann.py):
# AB2's known limits (pure diffusion D = 1/4, full upwind C = 1/2, central unstable, the small-beta
# asymptote 1.5 beta^(1/3)). Debian's python3 (numpy).
find_program(VEHAERO_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(VEHAERO_PYTHON3 python3)
if(VEHAERO_PYTHON3)
  add_test(NAME time_step_von_neumann COMMAND ${VEHAERO_PYTHON3}
                                              ${PROJECT_SOURCE_DIR}/benchmarks/time_step/von_neumann.py --self-test)
  set_tests_properties(time_step_von_neumann PROPERTIES LABELS "analysis" FAIL_REGULAR_EXPRESSION "FAIL")
endif()
