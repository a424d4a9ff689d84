# Every apps/<name>.cpp is one command-line app called <name>.
find_package(CLI11 REQUIRED)
file(GLOB app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source IN LISTS app_sources)
  get_filename_component(app ${source} NAME_WE)
  add_executable(${app} ${source})
  target_link_libraries(${app} PRIVATE vehaero::vehaero CLI11::CLI11)
  target_compile_definitions(${app} PRIVATE VEHAERO_SCRIPTS_FROM_BINDIR="${VEHAERO_SCRIPTS_FROM_BINDIR}")
  vehaero_target_warnings(${app})
  install(TARGETS ${app} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()

# The scripts the apps call, where they look for them relative to their executable: the same
# relative place as in an install (share/vehaero/scripts), so a build directory anywhere makes plots.
foreach(script plot_crosswind.py compare_crosswind.py)
  configure_file(${PROJECT_SOURCE_DIR}/scripts/${script}
                 ${CMAKE_CURRENT_BINARY_DIR}/${VEHAERO_SCRIPTS_FROM_BINDIR}/${script} COPYONLY)
endforeach()
