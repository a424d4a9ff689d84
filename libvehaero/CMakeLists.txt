# One internal library per module (vehaero_<module>, alias vehaero::<module>); the umbrella target
# vehaero::vehaero links them all. Modules are listed in dependency order: a module may use only
# modules listed before it (see docs/architecture.md).
set(VEHAERO_MODULES core mesh io fv les motion flow tyre driver vehicle aero coupler capi)

# vehaero_add_module(<name> [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Called from src/<name>/CMakeLists.txt; the module's sources are the .cpp files of that folder.
function(vehaero_add_module name)
  cmake_parse_arguments(ARG "" "" "PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target vehaero_${name})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(NOT sources)
    message(STATUS "module ${name}: no sources yet, skipped")
    return()
  endif()
  # A module may use only modules that exist (those listed before it).
  foreach(dep IN LISTS ARG_PUBLIC_DEPS ARG_PRIVATE_DEPS)
    if(dep MATCHES "^vehaero::" AND NOT TARGET ${dep})
      message(FATAL_ERROR "module ${name} depends on ${dep}, which has no sources")
    endif()
  endforeach()
  add_library(${target} ${sources})
  add_library(vehaero::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME vehaero_${name}
                                             VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                                             INSTALL_RPATH "${VEHAERO_LIBRARY_INSTALL_RPATH}")
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/libvehaero/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  vehaero_target_warnings(${target})
  if(VEHAERO_SANITIZE)
    # A sanitized library needs the sanitizer runtimes in every program that links it, also in an
    # installed consumer's: the option travels with the exported target.
    target_link_options(${target} INTERFACE -fsanitize=address,undefined)
  endif()
  install(TARGETS ${target} EXPORT vehaeroTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  set_property(GLOBAL APPEND PROPERTY VEHAERO_MODULE_TARGETS ${target})
endfunction()

foreach(module IN LISTS VEHAERO_MODULES)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/src/${module}/CMakeLists.txt")
    add_subdirectory(src/${module})
  endif()
endforeach()

add_library(vehaero INTERFACE)
add_library(vehaero::vehaero ALIAS vehaero)
get_property(_module_targets GLOBAL PROPERTY VEHAERO_MODULE_TARGETS)
target_link_libraries(vehaero INTERFACE ${_module_targets})
install(TARGETS vehaero EXPORT vehaeroTargets)
install(DIRECTORY include/vehaero DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
