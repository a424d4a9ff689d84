# The C API (vehaero/capi/vehaero.h): one library, vehaero_capi (target vehaero::capi), whose
# interface is plain C: no C++ standard, no third-party headers or libraries asked of its users
# (the C++ modules are private dependencies, found through the library's RUNPATH).
add_library(vehaero_capi capi.cpp)
add_library(vehaero::capi ALIAS vehaero_capi)
set_target_properties(vehaero_capi PROPERTIES EXPORT_NAME capi OUTPUT_NAME vehaero_capi VERSION ${PROJECT_VERSION}
                                              SOVERSION ${PROJECT_VERSION_MAJOR}
                                              INSTALL_RPATH "${VEHAERO_LIBRARY_INSTALL_RPATH}")
target_include_directories(vehaero_capi PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/libvehaero/include>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(vehaero_capi PRIVATE cxx_std_17)
target_compile_definitions(vehaero_capi PRIVATE VEHAERO_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(vehaero_capi PRIVATE vehaero::coupler PETSc::PETSc Kokkos::kokkos)
vehaero_target_warnings(vehaero_capi)
if(VEHAERO_SANITIZE)
  target_link_options(vehaero_capi INTERFACE -fsanitize=address,undefined)
endif()
install(TARGETS vehaero_capi EXPORT vehaeroTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
set_property(GLOBAL APPEND PROPERTY VEHAERO_MODULE_TARGETS vehaero_capi)
