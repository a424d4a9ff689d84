cmake_minimum_required(VERSION 3.20)
project(vehaero VERSION 0.1.0 DESCRIPTION "Coupled LES and vehicle dynamics of road vehicles in crosswinds"
        LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(BUILD_SHARED_LIBS "Build the library modules as shared libraries" ON)
option(VEHAERO_BUILD_TESTS "Build the Catch2 test suite" ON)
option(VEHAERO_BUILD_APPS "Build the command-line apps" ON)
option(VEHAERO_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(VEHAERO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VEHAERO_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
# libFuzzer harnesses of the file readers (fuzz/, scripts/run-fuzz.sh): needs clang, instruments
# everything with AddressSanitizer, UBSan and libFuzzer's coverage.
option(VEHAERO_FUZZ "Build the libFuzzer harnesses of the readers (clang only)" OFF)

include(GNUInstallDirs)
# Relocatable install: the apps find the libraries, and the libraries each other, relative to their
# own location ($ORIGIN), so an install copied or installed to any prefix runs without
# LD_LIBRARY_PATH. Dependencies outside the system's directories (PETSc's) keep their absolute path.
file(RELATIVE_PATH VEHAERO_BINDIR_TO_LIBDIR "${CMAKE_INSTALL_FULL_BINDIR}" "${CMAKE_INSTALL_FULL_LIBDIR}")
file(RELATIVE_PATH VEHAERO_BINDIR_TO_DATADIR "${CMAKE_INSTALL_FULL_BINDIR}" "${CMAKE_INSTALL_FULL_DATADIR}")
set(CMAKE_INSTALL_RPATH "$ORIGIN/${VEHAERO_BINDIR_TO_LIBDIR}")
set(VEHAERO_LIBRARY_INSTALL_RPATH "$ORIGIN")
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)
# Where the apps find the scripts they call, relative to their executable (the same in the build
# tree, where apps/CMakeLists.txt copies them, and in an install).
set(VEHAERO_SCRIPTS_FROM_BINDIR "${VEHAERO_BINDIR_TO_DATADIR}/vehaero/scripts")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(VehaeroDependencies)
include(VehaeroWarnings)

if(VEHAERO_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VEHAERO_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++-14 "
                        "-DCMAKE_C_COMPILER=clang-14")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
add_subdirectory(libvehaero)
if(VEHAERO_FUZZ)
  add_subdirectory(fuzz)
endif()
if(VEHAERO_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(VEHAERO_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(VEHAERO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Package configuration: find_package(vehaero) then target_link_libraries(app vehaero::vehaero).
include(CMakePackageConfigHelpers)
set(VEHAERO_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/vehaero")
install(EXPORT vehaeroTargets NAMESPACE vehaero:: DESTINATION "${VEHAERO_CMAKE_DIR}")
configure_package_config_file(cmake/vehaeroConfig.cmake.in "${CMAKE_CURRENT_BINARY_DIR}/vehaeroConfig.cmake"
                              INSTALL_DESTINATION "${VEHAERO_CMAKE_DIR}")
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/vehaeroConfigVersion.cmake"
                                 COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/vehaeroConfig.cmake" "${CMAKE_CURRENT_BINARY_DIR}/vehaeroConfigVersion.cmake"
              cmake/VehaeroPublicDependencies.cmake cmake/VehaeroDependencies.cmake cmake/FindPETSc.cmake
              cmake/FindCGNS.cmake cmake/FindScotch.cmake
        DESTINATION "${VEHAERO_CMAKE_DIR}")

# pkg-config: vehaero.pc (the C++ library) and vehaero-c.pc (the C API alone).
include(VehaeroPkgConfig)

# The scripts the apps call and the example cases, under share/vehaero.
install(PROGRAMS scripts/plot_crosswind.py scripts/compare_crosswind.py
        DESTINATION "${CMAKE_INSTALL_DATADIR}/vehaero/scripts")
install(DIRECTORY examples/ DESTINATION "${CMAKE_INSTALL_DATADIR}/vehaero/examples")
