# Finds every third-party dependency of libvehaero: those of its public interface
# (VehaeroPublicDependencies.cmake) and those its sources use privately. Included by the top-level
# CMakeLists.txt, and by the installed vehaeroConfig.cmake only for static libraries (whose private
# dependencies travel to the final link).
include(CMakeFindDependencyMacro)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_LIST_DIR}")
include("${CMAKE_CURRENT_LIST_DIR}/VehaeroPublicDependencies.cmake")

find_dependency(tomlplusplus)
find_dependency(PETSc)
find_dependency(CGNS)
find_dependency(Scotch)
find_dependency(Boost 1.74)  # header-only use: the Graph Library's reverse Cuthill–McKee (mesh/renumber)
