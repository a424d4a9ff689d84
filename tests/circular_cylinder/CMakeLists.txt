vehaero_add_test(test_circular_cylinder_mesh SOURCES test_circular_cylinder_mesh.cpp LABELS mesh)

# The analysis of the oscillating-cylinder case (examples/oscillating_cylinder) on synthetic force
# histories of known Morison coefficients: recovered, a wrong one rejected. Debian's python3 first
# (it has numpy and matplotlib; a python3 earlier on PATH may not).
find_program(VEHAERO_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(VEHAERO_PYTHON3 python3)
if(VEHAERO_PYTHON3)
  add_test(NAME circular_cylinder_inline_force_analysis
           COMMAND ${VEHAERO_PYTHON3} ${PROJECT_SOURCE_DIR}/examples/oscillating_cylinder/analyse_inline_force.py --self-test)
  set_tests_properties(circular_cylinder_inline_force_analysis PROPERTIES LABELS "analysis"
                       PASS_REGULAR_EXPRESSION "self-test passed")
endif()

# vehaero-flow builds the example's mesh (generator = "circular_cylinder": 21 248 nodes) and runs
# 3 steps of it, writing the force history; a bad mesh key is reported with its file, line and key.
if(TARGET vehaero-flow)
  set(run_app ${PROJECT_SOURCE_DIR}/tests/support/run_app.cmake)
  set(work ${CMAKE_CURRENT_BINARY_DIR})
  add_test(NAME circular_cylinder_example_short_run
           COMMAND ${CMAKE_COMMAND} -DAPP=$<TARGET_FILE:vehaero-flow>
                   "-DARGS=${PROJECT_SOURCE_DIR}/examples/oscillating_cylinder/oscillating_cylinder.toml|--steps|3|--output-dir|${work}/short"
                   "-DEXPECT=21248 nodes, 10496 elements@@3 steps to t" -DOUTPUT_DIR=${work}/short
                   "-DOUTPUT_FILES=forces.csv|history.csv" -P ${run_app})
  add_test(NAME circular_cylinder_bad_key
           COMMAND ${CMAKE_COMMAND} -DAPP=$<TARGET_FILE:vehaero-flow> "-DARGS=${work}/bad_key.toml|--output-dir|${work}/bad"
                   "-DCASE_TEXT=[mesh]\ngenerator = 'circular_cylinder'\ncells_around = 30\n[flow]\nkinematic_viscosity = 0.01\n[run]\nsteps = 1\n"
                   -DCASE_FILE=${work}/bad_key.toml "-DEXPECT=bad_key\\.toml:3@@cells_around@@multiple of 4"
                   -DEXPECT_FAILURE=ON -DOUTPUT_DIR=${work}/bad -DNO_OUTPUT=ON -P ${run_app})
  set_tests_properties(circular_cylinder_example_short_run circular_cylinder_bad_key PROPERTIES
                       LABELS "integration" ENVIRONMENT "${VEHAERO_MPI_ENV}")
endif()

# The moving-body benchmark of the non-inertial frame (examples/oscillating_cylinder, Dütsch et al.
# 1998, Re 100, KC 5): the full example (12 500 steps on 21 248 nodes, about 5 minutes on one core of
# a loaded 2-core machine) and the Morison coefficients of its last 4 periods against the published
# ones (c_d 2.09, c_i 1.45; measured 2.064 and 1.424, -1.3 % and -1.8 %): 5 % each, and the force
# curve within 10 % rms of the digitised points (measured 4.9 %; the points' own uncertainty 3.7 %).
if(TARGET vehaero-flow AND VEHAERO_PYTHON3)
  set(example ${PROJECT_SOURCE_DIR}/examples/oscillating_cylinder)
  add_test(NAME oscillating_cylinder_run
           COMMAND ${CMAKE_COMMAND} -DAPP=$<TARGET_FILE:vehaero-flow>
                   "-DARGS=${example}/oscillating_cylinder.toml|--output-dir|${work}/oscillating"
                   "-DEXPECT=21248 nodes@@12500 steps to t = 50" -DOUTPUT_DIR=${work}/oscillating
                   "-DOUTPUT_FILES=forces.csv|history.csv" -P ${run_app})
  set_tests_properties(oscillating_cylinder_run PROPERTIES FIXTURES_SETUP oscillating_cylinder TIMEOUT 3600 COST 5000
                       LABELS "validation;long" ENVIRONMENT "${VEHAERO_MPI_ENV}")
  add_test(NAME oscillating_cylinder_published
           COMMAND ${VEHAERO_PYTHON3} ${example}/analyse_inline_force.py ${work}/oscillating/forces.csv --periods 4
                   --plot ${work}/oscillating/inline_force.png --summary ${work}/oscillating/summary.txt)
  # "long" too: CTest runs a test's fixture set-up with it, so -LE long must leave this out as well.
  set_tests_properties(oscillating_cylinder_published PROPERTIES FIXTURES_REQUIRED oscillating_cylinder
                       LABELS "validation;long")
endif()
