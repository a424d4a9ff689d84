# The third-party packages that libvehaero's public headers and exported targets need: what a project
# linking the shared libraries must find. Included by VehaeroDependencies.cmake (the build) and by the
# installed vehaeroConfig.cmake. Only C++ is asked of the consumer (MPI's CXX component).
include(CMakeFindDependencyMacro)

find_dependency(MPI COMPONENTS CXX)
find_dependency(Eigen3 3.3 NO_MODULE)
find_dependency(fmt)
find_dependency(Kokkos)  # fv's public headers use Kokkos views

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
