# libFuzzer harnesses of the file readers (configured only with -DVEHAERO_FUZZ=ON and clang; see
# scripts/run-fuzz.sh and docs/validation.md, "Fuzzed readers"). Each harness takes one input as the
# contents of a file, hands it to a reader and accepts a vehaero::Error as the answer to a bad file;
# any other exception, a crash, a hang or a sanitizer report is a finding.
set(VEHAERO_FUZZ_WORK "${CMAKE_CURRENT_BINARY_DIR}/work" CACHE PATH "where the harnesses write their input files")

function(vehaero_add_fuzzer name)
  add_executable(${name} ${name}.cpp fuzz_support.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE VEHAERO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             VEHAERO_FUZZ_WORK="${VEHAERO_FUZZ_WORK}")
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  vehaero_target_warnings(${name})
  add_dependencies(vehaero_fuzzers ${name})
endfunction()

add_custom_target(vehaero_fuzzers)  # every harness
vehaero_add_fuzzer(fuzz_case_file vehaero::mesh vehaero::vehicle)
# The apps' case readers need the whole library (a longer build): not in the default set of
# scripts/run-fuzz.sh; FUZZERS=fuzz_app_cases runs it.
vehaero_add_fuzzer(fuzz_app_cases vehaero::coupler vehaero::flow)
vehaero_add_fuzzer(fuzz_tir_file vehaero::tyre)
vehaero_add_fuzzer(fuzz_coefficient_csv vehaero::aero)
vehaero_add_fuzzer(fuzz_cgns_mesh vehaero::io vehaero::mesh)
# Writes the CGNS seed files (meshes of the generators, each element type) for fuzz_cgns_mesh.
add_executable(fuzz_make_cgns_seeds make_cgns_seeds.cpp)
target_link_libraries(fuzz_make_cgns_seeds PRIVATE vehaero::io vehaero::mesh)
add_dependencies(vehaero_fuzzers fuzz_make_cgns_seeds)
