# The strong-scaling model (benchmarks/scaling_model/scaling_model.py): its arithmetic on made-up
# inputs (P = 1 equals the per-node sum, perfect partitions with free communication scale linearly,
# halo, reduction and AMG-level terms by hand, the log parser), and the model run on the committed
# measured inputs. Debian's python3 first (it has numpy and matplotlib; a python3 earlier on PATH
# may not).
find_program(VEHAERO_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(VEHAERO_PYTHON3 python3)
if(VEHAERO_PYTHON3)
  set(model ${PROJECT_SOURCE_DIR}/benchmarks/scaling_model/scaling_model.py)
  add_test(NAME scaling_model_self_test COMMAND ${VEHAERO_PYTHON3} ${model} --self-test)
  set_tests_properties(scaling_model_self_test PROPERTIES LABELS "analysis" PASS_REGULAR_EXPRESSION "self-test passed"
                       FAIL_REGULAR_EXPRESSION "FAIL")
  add_test(NAME scaling_model_inputs COMMAND ${VEHAERO_PYTHON3} ${model})
  set_tests_properties(scaling_model_inputs PROPERTIES LABELS "analysis"
                       PASS_REGULAR_EXPRESSION "1024 +[0-9.]+ +[0-9]+ +[0-9]+ +[0-9.]+")
endif()
