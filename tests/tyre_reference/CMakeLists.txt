# MagicFormulaTyre against an implementation of PAC2002 written apart from it (pac2002_reference.py,
# Python with numpy), run on the truck tyre and on a variant with every scaling factor, the
# inflation pressure and the camber in play.
vehaero_add_test(test_tyre_reference SOURCES test_tyre_reference.cpp LABELS tyre)
target_include_directories(test_tyre_reference PRIVATE ${PROJECT_SOURCE_DIR}/tests/tyre)
target_compile_definitions(test_tyre_reference PRIVATE
                           VEHAERO_PAC2002_REFERENCE="${CMAKE_CURRENT_SOURCE_DIR}/pac2002_reference.py")
