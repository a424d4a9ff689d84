# Finds every third-party dependency of libvehaero. Included by the top-level CMakeLists.txt and by
# the installed vehaeroConfig.cmake, so that a consumer sees the same imported targets.
include(CMakeFindDependencyMacro)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_LIST_DIR}")

find_dependency(MPI COMPONENTS C CXX)
find_dependency(Eigen3 3.3 NO_MODULE)
find_dependency(fmt)
find_dependency(tomlplusplus)
find_dependency(PETSc)
find_dependency(CGNS)
find_dependency(Scotch)
find_dependency(Boost 1.74)  # header-only use: the Graph Library's reverse Cuthill–McKee (mesh/renumber)
find_dependency(Kokkos)

# Debian's KokkosConfig.cmake points Kokkos::kokkos at the non-existent /usr/lib/include; the
# headers live in ${Kokkos_INCLUDE_DIRS} (/usr/include/trilinos). Correct the target once.
if(TARGET Kokkos::kokkos)
  get_target_property(_vehaero_kokkos_inc Kokkos::kokkos INTERFACE_INCLUDE_DIRECTORIES)
  if(NOT _vehaero_kokkos_inc OR NOT EXISTS "${_vehaero_kokkos_inc}/Kokkos_Core.hpp")
    get_filename_component(_vehaero_kokkos_dir "${Kokkos_INCLUDE_DIRS}" REALPATH)
    if(NOT EXISTS "${_vehaero_kokkos_dir}/Kokkos_Core.hpp")
      find_path(_vehaero_kokkos_dir Kokkos_Core.hpp PATH_SUFFIXES trilinos REQUIRED)
    endif()
    set_target_properties(Kokkos::kokkos PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_vehaero_kokkos_dir}")
  endif()
endif()
