# Writes the truck-in-duct mesh as a polyMesh with vehaero-mesh --openfoam and runs OpenFOAM's
# checkMesh on it; passes on "Mesh OK." with upper-triangular ordering.
#   cmake -DMESH_APP=<vehaero-mesh> -DCHECKMESH=<checkMesh> -DELEMENTS=hexa -DCASE_DIR=<dir>
#         -DSYSTEM_DIR=<controlDict, fvSchemes, fvSolution> -P check_mesh.cmake
file(REMOVE_RECURSE "${CASE_DIR}")
file(COPY "${SYSTEM_DIR}/" DESTINATION "${CASE_DIR}/system")
execute_process(COMMAND "${MESH_APP}" --size 0.3 --elements ${ELEMENTS} --openfoam "${CASE_DIR}" RESULT_VARIABLE status
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "vehaero-mesh failed (${status}):\n${out}${err}")
endif()
# Debian's OpenFOAM finds its etc/ files through WM_PROJECT_DIR.
set(ENV{WM_PROJECT_DIR} /usr/share/openfoam)
execute_process(COMMAND "${CHECKMESH}" -case "${CASE_DIR}" RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT status EQUAL 0 OR NOT out MATCHES "Mesh OK\\." OR NOT out MATCHES "Upper triangular ordering OK")
  message(FATAL_ERROR "checkMesh does not pass the written polyMesh (exit ${status})")
endif()
