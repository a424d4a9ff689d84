# Install into WORK_DIR/stage, move it to WORK_DIR/moved (nothing may point back at the stage or the
# build tree), then build and run consumers and an installed app against the moved prefix. Every
# program runs with LD_LIBRARY_PATH unset. Fails on the first step that fails.
function(run_step)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=LD_LIBRARY_PATH ${ARGN} RESULT_VARIABLE rc
                  OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "step failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${ARGN}\n${out}")
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

set(stage "${WORK_DIR}/stage")
set(prefix "${WORK_DIR}/moved")
if(stage STREQUAL CONFIGURED_PREFIX)
  message(FATAL_ERROR "the test must install to a prefix other than the configured one")
endif()
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
run_step(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${stage}")
file(RENAME "${stage}" "${prefix}")
set(example "${prefix}/share/vehaero/examples/crosswind_truck/quasi_steady.toml")

# 1. A C++-only CMake project with find_package(vehaero).
run_step(${CMAKE_COMMAND} -S "${CONSUMER_SOURCE}" -B "${WORK_DIR}/cmake-build" -G "${GENERATOR}"
         "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_BUILD_TYPE=Release)
run_step(${CMAKE_COMMAND} --build "${WORK_DIR}/cmake-build")
run_step("${WORK_DIR}/cmake-build/consumer" "${example}")

# 2. The same program compiled with the flags of vehaero.pc.
execute_process(COMMAND ${CMAKE_COMMAND} -E env "PKG_CONFIG_PATH=${prefix}/${LIBDIR}/pkgconfig" pkg-config --cflags
                        --libs vehaero RESULT_VARIABLE rc OUTPUT_VARIABLE pc_flags ERROR_VARIABLE err
                OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "pkg-config vehaero failed: ${err}")
endif()
separate_arguments(pc_flags UNIX_COMMAND "${pc_flags}")
run_step("${CXX_COMPILER}" -std=c++17 -O1 "${CONSUMER_SOURCE}/main.cpp" -o "${WORK_DIR}/pc-consumer" ${pc_flags})
run_step("${WORK_DIR}/pc-consumer" "${example}")

# 3. The installed app on the installed example; its plot script is found under share/vehaero.
run_step("${prefix}/bin/vehaero-quasi-steady" "${example}" --duration 0.5 -o "${WORK_DIR}/qs_out")
if(NOT EXISTS "${WORK_DIR}/qs_out/quasi_steady.csv" OR NOT EXISTS "${WORK_DIR}/qs_out/summary.toml")
  message(FATAL_ERROR "the installed vehaero-quasi-steady wrote no quasi_steady.csv / summary.toml")
endif()
# The app tries python3, then /usr/bin/python3 (Debian's, with matplotlib from scripts/setup.sh).
set(no_matplotlib 1)
foreach(py python3 /usr/bin/python3)
  execute_process(COMMAND ${py} -c "import matplotlib" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
  if(rc EQUAL 0)
    set(no_matplotlib 0)
  endif()
endforeach()
if(NOT no_matplotlib)
  if(step_output MATCHES "plots skipped" OR NOT EXISTS "${WORK_DIR}/qs_out/fig11_deviation_yaw.png")
    message(FATAL_ERROR "the installed vehaero-quasi-steady made no plots:\n${step_output}")
  endif()
endif()

# 4. The C example (installed with the examples), compiled as C99 with the flags of vehaero-c.pc.
execute_process(COMMAND ${CMAKE_COMMAND} -E env "PKG_CONFIG_PATH=${prefix}/${LIBDIR}/pkgconfig" pkg-config --cflags
                        --libs vehaero-c RESULT_VARIABLE rc OUTPUT_VARIABLE pc_c_flags ERROR_VARIABLE err
                OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "pkg-config vehaero-c failed: ${err}")
endif()
separate_arguments(pc_c_flags UNIX_COMMAND "${pc_c_flags}")
set(examples "${prefix}/share/vehaero/examples")
run_step("${C_COMPILER}" -std=c99 -Wall -Wextra -pedantic -Werror "${examples}/c_coupling/couple.c" -o
         "${WORK_DIR}/couple-c" ${pc_c_flags} -lm)
run_step("${WORK_DIR}/couple-c" "${examples}/vehicles/truck_9t.toml" quasi-steady "${examples}/crosswind_truck/quasi_steady.toml" 1.0)
if(NOT step_output MATCHES "peak lateral deviation Y = ")
  message(FATAL_ERROR "the C example printed no result:\n${step_output}")
endif()

# 5. The Python (ctypes) example of docs/user_guide.md, as printed there, on the installed library.
# An interpreter without the sanitizer runtimes cannot load sanitized libraries: not in that build.
if(SANITIZE)
  message(STATUS "the Python example is not run in the sanitizer build")
  return()
endif()
file(READ "${USER_GUIDE}" guide)
string(FIND "${guide}" "<!-- tested: python-ctypes -->" at)
if(at LESS 0)
  message(FATAL_ERROR "${USER_GUIDE}: no '<!-- tested: python-ctypes -->' marker before the ctypes example")
endif()
string(SUBSTRING "${guide}" ${at} -1 guide)
string(FIND "${guide}" "```python\n" begin)
string(SUBSTRING "${guide}" ${begin} -1 guide)
string(LENGTH "```python\n" skip)
string(SUBSTRING "${guide}" ${skip} -1 guide)
string(FIND "${guide}" "```" end)
string(SUBSTRING "${guide}" 0 ${end} snippet)
file(WRITE "${WORK_DIR}/ctypes_example.py" "${snippet}")
set(py python3)
if(EXISTS /usr/bin/python3)
  set(py /usr/bin/python3)
endif()
run_step(${CMAKE_COMMAND} -E env "VEHAERO_PREFIX=${prefix}" ${py} "${WORK_DIR}/ctypes_example.py")
if(NOT step_output MATCHES "Y = [-0-9.]+ m")
  message(FATAL_ERROR "the ctypes example printed no result:\n${step_output}")
endif()
