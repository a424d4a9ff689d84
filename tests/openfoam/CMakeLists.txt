vehaero_add_test(test_openfoam_polymesh SOURCES test_openfoam_polymesh.cpp LABELS io)

# OpenFOAM's own checkMesh on the truck-in-duct polyMesh of vehaero-mesh, when OpenFOAM is installed
# (Debian's openfoam package: bash scripts/setup.sh --with-openfoam).
find_program(VEHAERO_CHECKMESH checkMesh)
if(VEHAERO_CHECKMESH AND TARGET vehaero-mesh)
  foreach(elements hexa tetra mixed)
    add_test(NAME openfoam_checkmesh_${elements}
             COMMAND ${CMAKE_COMMAND} -DMESH_APP=$<TARGET_FILE:vehaero-mesh> -DCHECKMESH=${VEHAERO_CHECKMESH}
                     -DELEMENTS=${elements} -DCASE_DIR=${CMAKE_CURRENT_BINARY_DIR}/checkmesh_${elements}
                     -DSYSTEM_DIR=${CMAKE_CURRENT_SOURCE_DIR}/case_system -P ${CMAKE_CURRENT_SOURCE_DIR}/check_mesh.cmake)
    set_tests_properties(openfoam_checkmesh_${elements} PROPERTIES LABELS "io;integration;openfoam")
  endforeach()
endif()
