# Faults in a run (library level): divergence, truncated / foreign input files, unwritable output.
# The same faults through the apps (vehaero-flow, vehaero-crosswind), with the 2-rank abort, are the
# script tests below.
vehaero_add_test(test_faults SOURCES test_faults.cpp RANKS 1 2 LABELS faults)

set(faults ${CMAKE_CURRENT_SOURCE_DIR}/app_faults.sh)
set(work ${CMAKE_CURRENT_BINARY_DIR})
set(mpirun "MPIRUN=${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG}")
if(TARGET vehaero-flow)
  set(app $<TARGET_FILE:vehaero-flow>)
  set(tiny ${PROJECT_SOURCE_DIR}/tests/flow_app/tiny_cavity.toml)
  set(flow_app_work ${PROJECT_BINARY_DIR}/tests/flow_app)
  add_test(NAME faults_flow_divergence
           COMMAND bash ${faults} flow-divergence ${app} ${work}/divergence ${CMAKE_CURRENT_SOURCE_DIR}/diverging_cavity.toml)
  # The checkpoints of flow_app_tiny_np2 (2 ranks) and the outputs of flow_app_tiny (1 rank).
  add_test(NAME faults_flow_rank_error_np2
           COMMAND ${CMAKE_COMMAND} -E env ${mpirun} bash ${faults} rank-error ${app} ${work}/rank_error ${tiny}
                   ${flow_app_work}/np2)
  set_tests_properties(faults_flow_rank_error_np2 PROPERTIES FIXTURES_REQUIRED flow_app_np2 PROCESSORS 2)
  add_test(NAME faults_flow_foreign_checkpoint
           COMMAND bash ${faults} foreign-checkpoint ${app} ${work}/foreign_checkpoint ${tiny} checkpoint
                   ${PROJECT_SOURCE_DIR}/examples/tyres/truck_315_80R22.5_pac2002.tir checkpoint.0of1)
  add_test(NAME faults_flow_output_not_writable
           COMMAND bash ${faults} output-not-writable ${app} ${work}/not_writable ${tiny} --steps 5 --output-dir)
  add_test(NAME faults_flow_disk_full COMMAND bash ${faults} disk-full ${app} ${work}/disk_full ${tiny} ${flow_app_work}/np1)
  set_tests_properties(faults_flow_disk_full PROPERTIES FIXTURES_REQUIRED flow_app_np1)
  set_tests_properties(faults_flow_divergence faults_flow_rank_error_np2 faults_flow_foreign_checkpoint
                       faults_flow_output_not_writable faults_flow_disk_full
                       PROPERTIES LABELS "faults;integration" ENVIRONMENT "${VEHAERO_MPI_ENV}" TIMEOUT 900)
  set_tests_properties(faults_flow_rank_error_np2 PROPERTIES LABELS "faults;integration;mpi")
endif()

if(TARGET vehaero-crosswind)
  set(app $<TARGET_FILE:vehaero-crosswind>)
  # The tiny coupled case of tests/crosswind_app with the vehicle file's path made absolute, and a
  # variant at a far too large time step (Courant 50, steps up to 0.5 s) that diverges.
  file(READ ${PROJECT_SOURCE_DIR}/tests/crosswind_app/tiny_coupled.toml tiny_text)
  string(REPLACE "../../examples/vehicles" "${PROJECT_SOURCE_DIR}/examples/vehicles" tiny_text "${tiny_text}")
  file(WRITE ${work}/tiny_coupled.toml "${tiny_text}")
  string(REPLACE "[flow]\n" "[flow]\ncourant = 50\n" diverging_text "${tiny_text}")
  string(REPLACE "max_time_step = 0.02" "max_time_step = 0.5" diverging_text "${diverging_text}")
  file(WRITE ${work}/diverging_coupled.toml "${diverging_text}")
  set(tiny ${work}/tiny_coupled.toml)
  add_test(NAME faults_crosswind_divergence
           COMMAND bash ${faults} crosswind-divergence ${app} ${work}/cw_divergence ${work}/diverging_coupled.toml
                   ${PROJECT_BINARY_DIR}/tests/crosswind_app/tiny/precursor.checkpoint.0of1)
  set_tests_properties(faults_crosswind_divergence PROPERTIES FIXTURES_REQUIRED crosswind_tiny)
  add_test(NAME faults_crosswind_rank_error_np2
           COMMAND ${CMAKE_COMMAND} -E env ${mpirun} bash ${faults} crosswind-rank-error ${app} ${work}/cw_rank_error ${tiny})
  set_tests_properties(faults_crosswind_rank_error_np2 PROPERTIES PROCESSORS 2)
  add_test(NAME faults_crosswind_foreign_checkpoint
           COMMAND bash ${faults} foreign-checkpoint ${app} ${work}/cw_foreign_checkpoint ${tiny} coupled.checkpoint
                   ${PROJECT_SOURCE_DIR}/examples/tyres/truck_315_80R22.5_pac2002.tir coupled.checkpoint.0of1)
  add_test(NAME faults_crosswind_output_not_writable
           COMMAND bash ${faults} output-not-writable ${app} ${work}/cw_not_writable ${tiny} --end-time 0.02 --output-dir)
  set_tests_properties(faults_crosswind_divergence faults_crosswind_rank_error_np2 faults_crosswind_foreign_checkpoint
                       faults_crosswind_output_not_writable
                       PROPERTIES LABELS "faults;integration" ENVIRONMENT "${VEHAERO_MPI_ENV}" TIMEOUT 900)
  set_tests_properties(faults_crosswind_rank_error_np2 PROPERTIES LABELS "faults;integration;mpi")
endif()
