# vehaero-crosswind with the reduced-order models of examples/crosswind_truck/coupled.toml (its
# committed tables; no mesh, a few seconds): --aero quasi-steady reproduces vehaero-quasi-steady on
# the same table and wind; --aero strip runs with the committed calibration; a case without the
# strip model's files is refused naming the table.
# (flow_app_compare_csv comes from tests/flow_app: used by name only.)
if(TARGET vehaero-crosswind AND TARGET vehaero-quasi-steady)
  add_test(NAME strip_app_reduced_models
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reduced_models.sh $<TARGET_FILE:vehaero-crosswind>
                   $<TARGET_FILE:vehaero-quasi-steady> $<TARGET_FILE:flow_app_compare_csv> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/work)
  set_tests_properties(strip_app_reduced_models PROPERTIES LABELS "app" TIMEOUT 300)
endif()
