# Installs the build tree into a prefix other than the configured one, moves that install elsewhere,
# and uses it as a user would, with no LD_LIBRARY_PATH: a C++-only CMake project and a pkg-config
# build of the same program, both run, and the installed vehaero-quasi-steady run on the installed
# example (plots included when python3 has matplotlib); then the C example built with vehaero-c.pc and
# the Python (ctypes) example of docs/user_guide.md, both run on the installed library.
add_test(NAME install_consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
                 -DCONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer -DGENERATOR=${CMAKE_GENERATOR}
                 -DCONFIGURED_PREFIX=${CMAKE_INSTALL_PREFIX} -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER} -DC_COMPILER=${CMAKE_C_COMPILER}
                 -DUSER_GUIDE=${PROJECT_SOURCE_DIR}/docs/user_guide.md -DSANITIZE=${VEHAERO_SANITIZE}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(install_consumer PROPERTIES LABELS "install" ENVIRONMENT "${VEHAERO_MPI_ENV}")
