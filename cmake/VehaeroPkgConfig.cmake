# Writes and installs vehaero.pc (the C++ library, all modules) and vehaero-c.pc (the C API of
# vehaero/capi/vehaero.h alone). The prefix is taken relative to the .pc file (${pcfiledir}), so a
# relocated install stays usable; Libs carries an rpath to the library directory, so a program
# linked with `pkg-config --libs` runs without LD_LIBRARY_PATH.
set(VEHAERO_PKGCONFIG_DIR "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
file(RELATIVE_PATH _vehaero_pc_to_prefix "${CMAKE_INSTALL_PREFIX}/${VEHAERO_PKGCONFIG_DIR}" "${CMAKE_INSTALL_PREFIX}")
string(REGEX REPLACE "/$" "" _vehaero_pc_to_prefix "${_vehaero_pc_to_prefix}")

# The modules, most dependent first (the order a static link wants).
get_property(_vehaero_modules GLOBAL PROPERTY VEHAERO_MODULE_TARGETS)
list(REVERSE _vehaero_modules)
set(VEHAERO_PC_MODULE_LIBS "")
foreach(_m IN LISTS _vehaero_modules)
  string(APPEND VEHAERO_PC_MODULE_LIBS " -l${_m}")
endforeach()

# What the public headers need besides eigen3 and fmt (which have .pc files): MPI's C++ flags and
# libraries (from FindMPI) and Kokkos (Debian's has no .pc file).
set(VEHAERO_PC_EXTRA_CFLAGS "")
foreach(_dir IN LISTS MPI_CXX_INCLUDE_DIRS)
  string(APPEND VEHAERO_PC_EXTRA_CFLAGS " -I${_dir}")
endforeach()
foreach(_opt IN LISTS MPI_CXX_COMPILE_OPTIONS)
  string(APPEND VEHAERO_PC_EXTRA_CFLAGS " ${_opt}")
endforeach()
get_target_property(_vehaero_kokkos_inc Kokkos::kokkos INTERFACE_INCLUDE_DIRECTORIES)
foreach(_dir IN LISTS _vehaero_kokkos_inc)
  string(APPEND VEHAERO_PC_EXTRA_CFLAGS " -I${_dir}")
endforeach()
set(VEHAERO_PC_EXTRA_LIBS "")
get_target_property(_vehaero_kokkos_libs Kokkos::kokkos INTERFACE_LINK_LIBRARIES)
foreach(_lib IN LISTS _vehaero_kokkos_libs)
  if(_lib MATCHES "^[A-Za-z0-9_]+$")  # plain library names; Debian's list also holds a -D flag
    string(APPEND VEHAERO_PC_EXTRA_LIBS " -l${_lib}")
  endif()
endforeach()
foreach(_lib IN LISTS MPI_CXX_LIBRARIES)
  string(APPEND VEHAERO_PC_EXTRA_LIBS " ${_lib}")
endforeach()
string(STRIP "${MPI_CXX_LINK_FLAGS}" _vehaero_mpi_link)
if(_vehaero_mpi_link)
  string(APPEND VEHAERO_PC_EXTRA_LIBS " ${_vehaero_mpi_link}")
endif()

# A sanitized library needs the sanitizer runtimes first in every program that links it.
set(VEHAERO_PC_SANITIZE_LIBS "")
if(VEHAERO_SANITIZE)
  set(VEHAERO_PC_SANITIZE_LIBS " -fsanitize=address,undefined")
endif()

configure_file("${CMAKE_CURRENT_LIST_DIR}/vehaero.pc.in" "${PROJECT_BINARY_DIR}/vehaero.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/vehaero.pc" DESTINATION "${VEHAERO_PKGCONFIG_DIR}")
if(TARGET vehaero_capi)
  configure_file("${CMAKE_CURRENT_LIST_DIR}/vehaero-c.pc.in" "${PROJECT_BINARY_DIR}/vehaero-c.pc" @ONLY)
  install(FILES "${PROJECT_BINARY_DIR}/vehaero-c.pc" DESTINATION "${VEHAERO_PKGCONFIG_DIR}")
endif()
