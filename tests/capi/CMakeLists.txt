# The C API: in-process checks against the C++ library, and the C example of examples/c_coupling
# built as C and run on the quasi-steady case and on a tiny LES case (on 1 and 2 ranks): the exit status
# counts, and any "failed" (a call that did not return VEHAERO_OK), nan or inf in the output fails it.
vehaero_add_test(test_capi SOURCES test_capi.cpp RANKS 1 2 LABELS capi)
target_link_libraries(test_capi PRIVATE vehaero::capi)

add_executable(example_c_coupling ${PROJECT_SOURCE_DIR}/examples/c_coupling/couple.c)
target_link_libraries(example_c_coupling PRIVATE vehaero::capi m)
set_target_properties(example_c_coupling PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(example_c_coupling PRIVATE -Wall -Wextra -Wpedantic
                                                  $<$<BOOL:${VEHAERO_WARNINGS_AS_ERRORS}>:-Werror>)
set(_examples ${PROJECT_SOURCE_DIR}/examples)
# 3 s of the quasi-steady case: the truck is pushed sideways by the crosswind (entered at 0.80 s).
add_test(NAME example_c_coupling_quasi_steady
         COMMAND example_c_coupling ${_examples}/vehicles/truck_9t.toml quasi-steady
                 ${_examples}/crosswind_truck/quasi_steady.toml 3.0)
# A few steps of the LES of the tiny crosswind case, after a precursor of 0.04 s.
add_test(NAME example_c_coupling_les
         COMMAND example_c_coupling ${_examples}/vehicles/truck_9t.toml les
                 ${PROJECT_SOURCE_DIR}/tests/crosswind_app/tiny_coupled.toml 0.05 0.02 0.04)
# The same LES on 2 ranks (the model is collective).
add_test(NAME example_c_coupling_les_np2
         COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 ${MPIEXEC_PREFLAGS} $<TARGET_FILE:example_c_coupling>
                 ${_examples}/vehicles/truck_9t.toml les ${PROJECT_SOURCE_DIR}/tests/crosswind_app/tiny_coupled.toml
                 0.05 0.02 0.04)
set_tests_properties(example_c_coupling_quasi_steady example_c_coupling_les example_c_coupling_les_np2 PROPERTIES
                     LABELS capi ENVIRONMENT "${VEHAERO_MPI_ENV}"
                     FAIL_REGULAR_EXPRESSION "failed|nan|inf")
set_tests_properties(example_c_coupling_les_np2 PROPERTIES PROCESSORS 2 LABELS "capi;mpi")
