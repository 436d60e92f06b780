# The library as a user without GoogleTest builds it, then a separate project using it:
# a plain configure of the source tree with GoogleTest hidden
# (-DCMAKE_DISABLE_FIND_PACKAGE_GTest=ON: the tests must turn themselves off, say so and
# fetch nothing), `cmake --build`, `cmake --install` into a scratch prefix, then
# examples/cpp configured, built and run against that installed copy (find_package).
# PLAIN_DIR sits beside the test build (build/cpp-plain next to build/cpp) so that ccache
# sees the same relative paths and the second build of the library is cache hits.
file(REMOVE_RECURSE "${WORK_DIR}" "${PLAIN_DIR}")
set(prefix "${WORK_DIR}/prefix")
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "${out}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(run_output "${out}${err}" PARENT_SCOPE)
endfunction()
if(NOT BUILD_TYPE)
  set(BUILD_TYPE Release)
endif()

run(${CMAKE_COMMAND} -S "${SOURCE_DIR}" -B "${PLAIN_DIR}" -DCMAKE_DISABLE_FIND_PACKAGE_GTest=ON
    "-DCMAKE_INSTALL_PREFIX=${prefix}")
if(NOT run_output MATCHES "GoogleTest not found, the C\\+\\+ tests are off")
  message(FATAL_ERROR "without GoogleTest the configure does not say the tests are off:\n${run_output}")
endif()
file(STRINGS "${PLAIN_DIR}/CMakeCache.txt" tests_option REGEX "^SIMMODHELI_BUILD_TESTS:")
if(NOT tests_option STREQUAL "SIMMODHELI_BUILD_TESTS:BOOL=OFF")
  message(FATAL_ERROR "without GoogleTest: ${tests_option} (expected OFF)")
endif()
if(EXISTS "${PLAIN_DIR}/_deps" OR EXISTS "${PLAIN_DIR}/tests")
  message(FATAL_ERROR "without GoogleTest the configure fetched or set up tests in ${PLAIN_DIR}")
endif()
run(${CMAKE_COMMAND} --build "${PLAIN_DIR}" --parallel 2)
run(${CMAKE_COMMAND} --install "${PLAIN_DIR}")
foreach(f include/simmodheli/model/helicopter.hpp include/simmodheli/version.hpp)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "cmake --install did not install ${f} into ${prefix}")
  endif()
endforeach()

run(${CMAKE_COMMAND} -S "${EXAMPLE_DIR}" -B "${WORK_DIR}/build"
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=${BUILD_TYPE})
run(${CMAKE_COMMAND} --build "${WORK_DIR}/build" --config ${BUILD_TYPE})
# The consumer must find the installed shared library, not the build tree's.
set(ENV{LD_LIBRARY_PATH} "${prefix}/lib:${prefix}/lib64:$ENV{LD_LIBRARY_PATH}")
run("${WORK_DIR}/build/simmodheli_example")
run("${WORK_DIR}/build/simmodheli_monte_carlo" - 8)
file(REMOVE_RECURSE "${PLAIN_DIR}")  # only a failed run leaves it, to look at
