vehaero_add_test(test_square_cylinder_mesh SOURCES test_square_cylinder_mesh.cpp LABELS mesh)

# The Re = 100 validation of issue 4 (examples/square_cylinder/re100.toml, the published set-up of
# Sohankar, Norberg & Davidson 1998): the full example run (12 679 steps on 29 572 nodes: 46
# minutes on one core of a loaded 2-core machine) and the comparison of St, mean Cd, rms Cl after t = 80
# with the published values, 5 % each. Plus fast checks of the [output.forces] input errors.
# Debian's python3 first: scripts/setup.sh installs matplotlib for it (a python3 earlier on PATH,
# e.g. from pyenv, may lack it).
find_program(VEHAERO_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(VEHAERO_PYTHON3 python3)
if(TARGET vehaero-flow AND VEHAERO_PYTHON3)
  set(run_app ${PROJECT_SOURCE_DIR}/tests/support/run_app.cmake)
  set(work ${CMAKE_CURRENT_BINARY_DIR})
  set(examples ${PROJECT_SOURCE_DIR}/examples/square_cylinder)
  add_test(NAME square_cylinder_re100_run
           COMMAND ${CMAKE_COMMAND} -DAPP=$<TARGET_FILE:vehaero-flow>
                   "-DARGS=${examples}/re100.toml|--output-dir|${work}/re100"
                   "-DEXPECT=29572 nodes@@steps to t = 160" -DOUTPUT_DIR=${work}/re100
                   "-DOUTPUT_FILES=forces.csv|history.csv" -P ${run_app})
  # COST: CTest starts it first, so the other tests run beside it instead of after it.
  set_tests_properties(square_cylinder_re100_run PROPERTIES FIXTURES_SETUP square_cylinder_re100 TIMEOUT 3600 COST 10000
                       LABELS "validation;long" ENVIRONMENT "${VEHAERO_MPI_ENV}")
  add_test(NAME square_cylinder_re100_published
           COMMAND ${VEHAERO_PYTHON3} ${examples}/analyse_forces.py ${work}/re100/forces.csv --skip 80
                   --reference ${PROJECT_SOURCE_DIR}/tests/data/reference/square_cylinder_benchmarks.csv
                   --case square_cylinder_Re100_Sohankar1998_beta0.05_uniform_TableIV_finest --tolerance 0.05
                   --plot ${work}/re100/history.png --summary ${work}/re100/summary.txt)
  # "long" too: CTest runs a test's fixture set-up with it, so -LE long must leave this out as well.
  set_tests_properties(square_cylinder_re100_published PROPERTIES FIXTURES_REQUIRED square_cylinder_re100
                       LABELS "validation;long")
  # The statistics themselves on synthetic histories of known St, mean Cd and rms Cl.
  add_test(NAME square_cylinder_force_analysis COMMAND ${VEHAERO_PYTHON3} ${examples}/analyse_forces.py --self-test)
  set_tests_properties(square_cylinder_force_analysis PROPERTIES LABELS "analysis"
                       PASS_REGULAR_EXPRESSION "self-test passed")

  # [output.forces] errors name the file, line and key; nothing is written.
  set(base "[mesh]\ngenerator = 'square_cylinder'\nupstream = 3.0\ndownstream = 4.0\nwidth = 5.0\n[mesh.spacing]\nnear = 0.5\nmargin_behind = 1.0\n[flow]\nkinematic_viscosity = 0.01\n")
  set(bcs "[[flow.boundary]]\npatch = 'inlet'\ntype = 'velocity_inlet'\nvelocity = [1.0, 0.0, 0.0]\n[[flow.boundary]]\npatch = 'outlet'\ntype = 'outlet'\n[[flow.boundary]]\npatch = 'bottom'\ntype = 'free_slip'\n[[flow.boundary]]\npatch = 'top'\ntype = 'free_slip'\n[[flow.boundary]]\npatch = 'front'\ntype = 'free_slip'\n[[flow.boundary]]\npatch = 'back'\ntype = 'free_slip'\n")
  set(run "[run]\nsteps = 3\n")
  add_test(NAME square_cylinder_forces_unknown_patch
           COMMAND ${CMAKE_COMMAND} -DAPP=$<TARGET_FILE:vehaero-flow> "-DARGS=${work}/unknown_patch.toml|--output-dir|${work}/bad1"
                   "-DCASE_TEXT=${base}${bcs}[[flow.boundary]]\npatch = 'cylinder'\ntype = 'no_slip'\n${run}[output.forces]\nfile = 'f.csv'\npatches = ['cylindre']\nreference_speed = 1.0\n"
                   -DCASE_FILE=${work}/unknown_patch.toml "-DEXPECT=unknown_patch\\.toml:[0-9]+@@patches@@cylindre"
                   -DEXPECT_FAILURE=ON -DOUTPUT_DIR=${work}/bad1 -DNO_OUTPUT=ON -P ${run_app})
  add_test(NAME square_cylinder_forces_wall_modelled
           COMMAND ${CMAKE_COMMAND} -DAPP=$<TARGET_FILE:vehaero-flow> "-DARGS=${work}/wall_modelled.toml|--output-dir|${work}/bad2"
                   "-DCASE_TEXT=${base}${bcs}[[flow.boundary]]\npatch = 'cylinder'\ntype = 'no_slip'\nwall_model = 'spalding'\n${run}[output.forces]\nfile = 'f.csv'\npatches = ['cylinder']\nreference_speed = 1.0\n"
                   -DCASE_FILE=${work}/wall_modelled.toml "-DEXPECT=3 steps to t" -DOUTPUT_DIR=${work}/bad2
                   -DOUTPUT_FILES=f.csv -P ${run_app})
  # (square_cylinder_forces_wall_modelled: a wall-modelled patch is integrated with the wall model's stress.)
  # A short run writes the force history with its columns.
  add_test(NAME square_cylinder_forces_short_run
           COMMAND ${CMAKE_COMMAND} -DAPP=$<TARGET_FILE:vehaero-flow> "-DARGS=${work}/short.toml|--output-dir|${work}/short"
                   "-DCASE_TEXT=${base}${bcs}[[flow.boundary]]\npatch = 'cylinder'\ntype = 'no_slip'\n${run}[output]\nhistory_interval = 1\n[output.forces]\nfile = 'forces.csv'\npatches = ['cylinder']\nreference_speed = 1.0\n"
                   -DCASE_FILE=${work}/short.toml "-DEXPECT=3 steps to t@@per step: closure"
                   -DOUTPUT_DIR=${work}/short -DOUTPUT_FILES=forces.csv
                   "-DOUTPUT_COLUMNS=forces.csv:step,time,Fx,Fy,Fz,Mx,My,Mz,Fx_pressure,Cx,Cy,Cz,CMx,CMy,CMz" -P ${run_app})
  set_tests_properties(square_cylinder_forces_unknown_patch square_cylinder_forces_wall_modelled
                       square_cylinder_forces_short_run PROPERTIES LABELS "integration" ENVIRONMENT "${VEHAERO_MPI_ENV}")
endif()
