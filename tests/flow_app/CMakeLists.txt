# Integration tests of the vehaero-flow app on a tiny lid-driven cavity (17 x 17 nodes, 300 steps,
# about a second): outputs and progress line, a misspelt key, 1 rank = 2 ranks, restart = one run.
if(TARGET vehaero-flow)
  add_executable(flow_app_compare_csv compare_csv.cpp)
  target_link_libraries(flow_app_compare_csv PRIVATE vehaero::vehaero)
  target_include_directories(flow_app_compare_csv PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
  vehaero_target_warnings(flow_app_compare_csv)

  # The comparison itself fails on a NaN (a diverged run must not compare as equal).
  add_test(NAME flow_app_compare_csv_fails_on_nan
           COMMAND ${CMAKE_CURRENT_BINARY_DIR}/flow_app_compare_csv ${CMAKE_CURRENT_SOURCE_DIR}/data/profile.csv
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/profile_nan.csv 1e-3)
  set_tests_properties(flow_app_compare_csv_fails_on_nan PROPERTIES
                       PASS_REGULAR_EXPRESSION "largest relative difference inf \\(column u\\)")
  add_test(NAME flow_app_compare_csv_nan_reference
           COMMAND ${CMAKE_CURRENT_BINARY_DIR}/flow_app_compare_csv ${CMAKE_CURRENT_SOURCE_DIR}/data/profile_nan.csv
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/profile.csv 1e-3)
  set_tests_properties(flow_app_compare_csv_nan_reference PROPERTIES
                       PASS_REGULAR_EXPRESSION "largest relative difference inf \\(column u\\)")

  set(script ${PROJECT_SOURCE_DIR}/tests/support/run_app.cmake)
  set(case ${CMAKE_CURRENT_SOURCE_DIR}/tiny_cavity.toml)
  set(work ${CMAKE_CURRENT_BINARY_DIR})
  set(app $<TARGET_FILE:vehaero-flow>)
  set(compare $<TARGET_FILE:flow_app_compare_csv>)
  set(mpirun "${MPIEXEC_EXECUTABLE}|${MPIEXEC_NUMPROC_FLAG}|2")
  set(outputs "fields.cgns|history.csv|probes.csv|centrelines.csv")
  # The last progress line with every field. The pressure residual is the solver's rtol (1e-12) or
  # below, and the divergence after the correction (in units of U / L) is at round-off (< 1e-10).
  set(progress
      "step +300 +t 9\\.80[0-9]+e\\+00 +dt [0-9.]+e-02 +Co 0\\.[0-9]+ +p_iter +[0-9]+ +p_res [0-9.]+e-1[2-9] +div [0-9.]+e-(1[0-9]|2[0-9]) +wall/step [0-9.]+e[-+][0-9]+ s +ETA [0-9.]+ s")

  add_test(NAME flow_app_tiny
           COMMAND ${CMAKE_COMMAND} -DAPP=${app} "-DARGS=${case}|--output-dir|${work}/np1" "-DEXPECT=${progress}@@300 steps to t"
                   -DOUTPUT_DIR=${work}/np1 "-DOUTPUT_FILES=${outputs}|checkpoint.0of1" -P ${script})
  set_tests_properties(flow_app_tiny PROPERTIES FIXTURES_SETUP flow_app_np1)

  add_test(NAME flow_app_tiny_np2
           COMMAND ${CMAKE_COMMAND} -DAPP=${app} "-DLAUNCHER=${mpirun}" "-DARGS=--case|${case}|--output-dir|${work}/np2"
                   "-DEXPECT=${progress}@@2 ranks" -DOUTPUT_DIR=${work}/np2
                   "-DOUTPUT_FILES=${outputs}|checkpoint.0of2|checkpoint.1of2" -P ${script})
  set_tests_properties(flow_app_tiny_np2 PROPERTIES FIXTURES_SETUP flow_app_np2 PROCESSORS 2)

  # Tolerance mode with rtol 1e-12: the two runs differ by the order of floating-point sums and by
  # the preconditioner (ICC against block Jacobi + ICC); the issue asks 1e-8 relative.
  add_test(NAME flow_app_ranks_agree COMMAND ${compare} ${work}/np1/centrelines.csv ${work}/np2/centrelines.csv 1e-8)
  set_tests_properties(flow_app_ranks_agree PROPERTIES FIXTURES_REQUIRED "flow_app_np1;flow_app_np2")

  # Restart: 150 steps, then 150 more from the checkpoint, against the 300-step run. The
  # checkpoint holds the whole FlowState (with the last pressure correction, the solve's initial
  # guess), so the continued run repeats the same arithmetic: the centrelines agree exactly.
  add_test(NAME flow_app_restart_first
           COMMAND ${CMAKE_COMMAND} -DAPP=${app} "-DARGS=${case}|--steps|150|--output-dir|${work}/half"
                   "-DEXPECT=150 steps to t" -DOUTPUT_DIR=${work}/half -DOUTPUT_FILES=checkpoint.0of1 -P ${script})
  set_tests_properties(flow_app_restart_first PROPERTIES FIXTURES_SETUP flow_app_half)
  add_test(NAME flow_app_restart_second
           COMMAND ${CMAKE_COMMAND} -DAPP=${app}
                   "-DARGS=${case}|--restart|${work}/half/checkpoint|--output-dir|${work}/resumed"
                   "-DEXPECT=restarted at step 150@@${progress}" -DOUTPUT_DIR=${work}/resumed
                   -DOUTPUT_FILES=centrelines.csv -P ${script})
  set_tests_properties(flow_app_restart_second PROPERTIES FIXTURES_REQUIRED flow_app_half FIXTURES_SETUP
                                                          flow_app_resumed)
  add_test(NAME flow_app_restart_agrees
           COMMAND ${compare} ${work}/np1/centrelines.csv ${work}/resumed/centrelines.csv 0)
  set_tests_properties(flow_app_restart_agrees PROPERTIES FIXTURES_REQUIRED "flow_app_np1;flow_app_resumed")

  # Restart into the same directory (the usual way to continue a run): the CSV histories keep the
  # first segment's rows up to the checkpoint and go on; the probe history then equals the one of
  # the uninterrupted run exactly (as above; the probes are written round-trip exact), and the first
  # fields file is kept beside the new one.
  add_test(NAME flow_app_continue_first
           COMMAND ${CMAKE_COMMAND} -DAPP=${app} "-DARGS=${case}|--steps|150|--output-dir|${work}/same"
                   "-DEXPECT=150 steps to t" -DOUTPUT_DIR=${work}/same "-DOUTPUT_FILES=probes.csv|checkpoint.0of1"
                   -P ${script})
  set_tests_properties(flow_app_continue_first PROPERTIES FIXTURES_SETUP flow_app_same)
  add_test(NAME flow_app_continue_second
           COMMAND ${CMAKE_COMMAND} -DAPP=${app}
                   "-DARGS=${case}|--restart|${work}/same/checkpoint|--output-dir|${work}/same"
                   "-DEXPECT=restarted at step 150@@probes.csv: continues 15 earlier rows@@fields.from150.cgns"
                   -P ${script})
  set_tests_properties(flow_app_continue_second PROPERTIES FIXTURES_REQUIRED flow_app_same FIXTURES_SETUP
                                                           flow_app_same_done)
  add_test(NAME flow_app_continue_agrees COMMAND ${compare} ${work}/np1/probes.csv ${work}/same/probes.csv 0)
  set_tests_properties(flow_app_continue_agrees PROPERTIES FIXTURES_REQUIRED "flow_app_np1;flow_app_same_done")
  # SIGTERM: the run closes its outputs and checkpoint, exits with 143, and continues from there.
  add_test(NAME flow_app_stop_and_continue
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stop_and_continue.sh ${app} ${case} ${work}/stopped)
  add_test(NAME flow_app_stop_and_continue_np2
           COMMAND ${CMAKE_COMMAND} -E env NP=2 bash ${CMAKE_CURRENT_SOURCE_DIR}/stop_and_continue.sh ${app} ${case}
                   ${work}/stopped2 ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2)
  set_tests_properties(flow_app_stop_and_continue_np2 PROPERTIES PROCESSORS 2)
  set_tests_properties(flow_app_continue_first flow_app_continue_second flow_app_continue_agrees
                       flow_app_stop_and_continue flow_app_stop_and_continue_np2 PROPERTIES LABELS "flow;integration" ENVIRONMENT "${VEHAERO_MPI_ENV}")

  # Node numbering: the same case with the generator's numbering ([mesh] numbering = "as_given")
  # instead of reverse Cuthill-McKee gives the same centrelines up to the order of floating-point
  # sums (1e-10; the pressure tolerance is 1e-12), and a checkpoint of the renumbered run is
  # refused by it (the node coordinates' fingerprint differs) without touching its outputs.
  file(READ ${case} tiny_case_text)
  string(REPLACE "elements = \"hexa\"" "elements = \"hexa\"\nnumbering = \"as_given\"" as_given_text
                 "${tiny_case_text}")
  file(WRITE ${work}/tiny_cavity_as_given.toml "${as_given_text}")
  add_test(NAME flow_app_as_given
           COMMAND ${CMAKE_COMMAND} -DAPP=${app} "-DARGS=${work}/tiny_cavity_as_given.toml|--output-dir|${work}/as_given"
                   "-DEXPECT=300 steps to t" -DOUTPUT_DIR=${work}/as_given -DOUTPUT_FILES=centrelines.csv -P ${script})
  set_tests_properties(flow_app_as_given PROPERTIES FIXTURES_SETUP flow_app_as_given)
  add_test(NAME flow_app_numbering_agrees
           COMMAND ${compare} ${work}/np1/centrelines.csv ${work}/as_given/centrelines.csv 1e-10)
  set_tests_properties(flow_app_numbering_agrees PROPERTIES FIXTURES_REQUIRED "flow_app_np1;flow_app_as_given")
  add_test(NAME flow_app_restart_other_numbering
           COMMAND ${CMAKE_COMMAND} -DAPP=${app}
                   "-DARGS=${work}/tiny_cavity_as_given.toml|--restart|${work}/half/checkpoint|--output-dir|${work}/as_given_restart"
                   "-DEXPECT=checkpoint\\.0of1@@other node positions or numbering" -DEXPECT_FAILURE=ON
                   -DOUTPUT_DIR=${work}/as_given_restart -DNO_OUTPUT=ON -P ${script})
  set_tests_properties(flow_app_restart_other_numbering PROPERTIES FIXTURES_REQUIRED flow_app_half)
  set_tests_properties(flow_app_as_given flow_app_numbering_agrees flow_app_restart_other_numbering
                       PROPERTIES LABELS "flow;integration" ENVIRONMENT "${VEHAERO_MPI_ENV}")

  # A misspelt key (line 11 of bad_key.toml): the message names file, line and key, the exit
  # status is non-zero and nothing is written (the output directory is not even created).
  set(bad ${CMAKE_CURRENT_SOURCE_DIR}/bad_key.toml)
  add_test(NAME flow_app_bad_key
           COMMAND ${CMAKE_COMMAND} -DAPP=${app} "-DARGS=${bad}|--output-dir|${work}/bad1"
                   "-DEXPECT=bad_key\\.toml:11@@kinematic_viscosty" -DEXPECT_FAILURE=ON -DOUTPUT_DIR=${work}/bad1
                   -DNO_OUTPUT=ON -P ${script})
  add_test(NAME flow_app_bad_key_np2
           COMMAND ${CMAKE_COMMAND} -DAPP=${app} "-DLAUNCHER=${mpirun}" "-DARGS=${bad}|--output-dir|${work}/bad2"
                   "-DEXPECT=bad_key\\.toml:11@@kinematic_viscosty" -DEXPECT_FAILURE=ON -DOUTPUT_DIR=${work}/bad2
                   -DNO_OUTPUT=ON -P ${script})
  # A wrong value: an unknown boundary type names its key and line.
  add_test(NAME flow_app_bad_value
           COMMAND ${CMAKE_COMMAND} -DAPP=${app} "-DARGS=${CMAKE_CURRENT_SOURCE_DIR}/bad_value.toml|--output-dir|${work}/bad3"
                   "-DEXPECT=bad_value\\.toml:[0-9]+@@type@@inlet" -DEXPECT_FAILURE=ON -DOUTPUT_DIR=${work}/bad3
                   -DNO_OUTPUT=ON -P ${script})
  # The two other mesh sources: the truck-in-duct generator (coarse, fixed 200 iterations, every
  # progress line must report them) and a CGNS file (the fields file of flow_app_tiny, which holds
  # its mesh and patches).
  add_test(NAME flow_app_truck
           COMMAND ${CMAKE_COMMAND} -DAPP=${app} "-DARGS=${CMAKE_CURRENT_SOURCE_DIR}/tiny_truck.toml|--output-dir|${work}/truck"
                   "-DEXPECT=nodes@@step +5 +t [0-9.]+e-02 .* p_iter +200 @@5 steps to t" -DOUTPUT_DIR=${work}/truck
                   "-DOUTPUT_FILES=history.csv|probes.csv" -P ${script})
  add_test(NAME flow_app_mesh_file
           COMMAND ${CMAKE_COMMAND} -DAPP=${app} "-DARGS=${work}/np1/mesh_file.toml|--output-dir|${work}/from_file"
                   -DCOPY_FILE=${CMAKE_CURRENT_SOURCE_DIR}/mesh_file.toml -DCOPY_TO=${work}/np1
                   "-DEXPECT=578 nodes, 256 elements@@20 steps to t" -DOUTPUT_DIR=${work}/from_file
                   -DOUTPUT_FILES=history.csv -P ${script})
  set_tests_properties(flow_app_mesh_file PROPERTIES FIXTURES_REQUIRED flow_app_np1)
  # The cavity of tiny_cavity.toml with its mesh from that file, 300 steps with every output, on 1
  # rank (read whole and renumbered) and on 2 ranks (read in parts, partitioned in parallel and
  # migrated: no rank holds the whole mesh; rank 0 gathers it for the fields file). The centrelines
  # and probes agree to 1e-8 relative, the bound of flow_app_ranks_agree (pressure rtol 1e-12; the
  # runs differ by the node order of floating-point sums and by the preconditioner).
  set(file_case ${CMAKE_CURRENT_SOURCE_DIR}/mesh_file_parallel.toml)
  set(file_outputs "fields.cgns|history.csv|probes.csv|centrelines.csv")
  add_test(NAME flow_app_mesh_file_np1
           COMMAND ${CMAKE_COMMAND} -DAPP=${app} "-DARGS=${work}/np1/mesh_file_parallel.toml|--output-dir|${work}/file_np1"
                   -DCOPY_FILE=${file_case} -DCOPY_TO=${work}/np1 "-DEXPECT=578 nodes, 256 elements, 1 rank@@300 steps to t"
                   -DOUTPUT_DIR=${work}/file_np1 "-DOUTPUT_FILES=${file_outputs}" -P ${script})
  set_tests_properties(flow_app_mesh_file_np1 PROPERTIES FIXTURES_REQUIRED flow_app_np1 FIXTURES_SETUP flow_app_file_np1)
  add_test(NAME flow_app_mesh_file_np2
           COMMAND ${CMAKE_COMMAND} -DAPP=${app} "-DLAUNCHER=${mpirun}"
                   "-DARGS=${work}/np1/mesh_file_parallel.toml|--output-dir|${work}/file_np2"
                   -DCOPY_FILE=${file_case} -DCOPY_TO=${work}/np1
                   "-DEXPECT=578 nodes, 256 elements, 2 ranks@@mesh read in parts@@300 steps to t"
                   -DOUTPUT_DIR=${work}/file_np2 "-DOUTPUT_FILES=${file_outputs}" -P ${script})
  set_tests_properties(flow_app_mesh_file_np2 PROPERTIES FIXTURES_REQUIRED "flow_app_np1;flow_app_file_np1"
                                                         FIXTURES_SETUP flow_app_file_np2 PROCESSORS 2)
  add_test(NAME flow_app_mesh_file_ranks_agree
           COMMAND ${compare} ${work}/file_np1/centrelines.csv ${work}/file_np2/centrelines.csv 1e-8)
  add_test(NAME flow_app_mesh_file_probes_agree
           COMMAND ${compare} ${work}/file_np1/probes.csv ${work}/file_np2/probes.csv 1e-8)
  set_tests_properties(flow_app_mesh_file_ranks_agree flow_app_mesh_file_probes_agree PROPERTIES
                       FIXTURES_REQUIRED "flow_app_file_np1;flow_app_file_np2")
  set_tests_properties(flow_app_mesh_file_np1 flow_app_mesh_file_np2 flow_app_mesh_file_ranks_agree
                       flow_app_mesh_file_probes_agree PROPERTIES LABELS "flow;integration"
                       ENVIRONMENT "${VEHAERO_MPI_ENV}")
  set_tests_properties(flow_app_mesh_file_np2 PROPERTIES LABELS "flow;integration;mpi")
  set_tests_properties(flow_app_truck flow_app_mesh_file flow_app_tiny flow_app_tiny_np2 flow_app_ranks_agree flow_app_restart_first
                       flow_app_restart_second flow_app_restart_agrees flow_app_bad_key flow_app_bad_key_np2
                       flow_app_bad_value PROPERTIES LABELS "flow;integration" ENVIRONMENT "${VEHAERO_MPI_ENV}")
  set_tests_properties(flow_app_tiny_np2 flow_app_bad_key_np2 PROPERTIES LABELS "flow;integration;mpi")
endif()

# The LES path of the app: Smagorinsky + Van Driest needs the wall data the app sets up, serially
# and on 2 ranks; the eddy viscosity is written with the fields.
if(TARGET vehaero-flow)
  set(les_case ${CMAKE_CURRENT_SOURCE_DIR}/tiny_cavity_les.toml)
  add_test(NAME flow_app_les
           COMMAND ${CMAKE_COMMAND} -DAPP=$<TARGET_FILE:vehaero-flow> "-DARGS=${les_case}|--output-dir|${CMAKE_CURRENT_BINARY_DIR}/les1"
                   "-DEXPECT=LES closure: smagorinsky@@100 steps to t" -DOUTPUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/les1
                   "-DOUTPUT_FILES=fields.cgns|history.csv" "-DOUTPUT_NAMES=fields.cgns:EddyViscosity,VelocityX,Pressure"
                   -P ${script})
  add_test(NAME flow_app_les_np2
           COMMAND ${CMAKE_COMMAND} -DAPP=$<TARGET_FILE:vehaero-flow>
                   "-DLAUNCHER=${MPIEXEC_EXECUTABLE}|${MPIEXEC_NUMPROC_FLAG}|2"
                   "-DARGS=${les_case}|--output-dir|${CMAKE_CURRENT_BINARY_DIR}/les2"
                   "-DEXPECT=LES closure: smagorinsky@@100 steps to t" -DOUTPUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/les2
                   "-DOUTPUT_FILES=fields.cgns|history.csv" "-DOUTPUT_NAMES=fields.cgns:EddyViscosity,VelocityX,Pressure"
                   -P ${script})
  set_tests_properties(flow_app_les flow_app_les_np2 PROPERTIES ENVIRONMENT "${VEHAERO_MPI_ENV}" LABELS "integration")
  set_tests_properties(flow_app_les_np2 PROPERTIES PROCESSORS 2)
endif()
