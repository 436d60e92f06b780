# A separate project using the library as installed: `cmake --install` of the build tree
# that ran this test (component cpp, the shared library, its headers and CMake package)
# into a scratch prefix, then examples/cpp configured, built and run against that copy
# through find_package. Only the example's two files are compiled: the library is the one
# the test build already made. (Against the Python wheel's copy:
# tests/python/test_cpp_from_wheel.py.)
file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "${out}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
endfunction()
if(NOT BUILD_TYPE)
  set(BUILD_TYPE Release)
endif()

run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --component cpp --prefix "${prefix}" --config ${BUILD_TYPE})
foreach(f include/simmodheli/model/helicopter.hpp include/simmodheli/version.hpp)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "cmake --install did not install ${f} into ${prefix}")
  endif()
endforeach()

run(${CMAKE_COMMAND} -S "${EXAMPLE_DIR}" -B "${WORK_DIR}/build"
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=${BUILD_TYPE})
run(${CMAKE_COMMAND} --build "${WORK_DIR}/build" --config ${BUILD_TYPE} --parallel 2)
# The consumer must find the installed shared library, not the build tree's.
set(ENV{LD_LIBRARY_PATH} "${prefix}/lib:${prefix}/lib64:$ENV{LD_LIBRARY_PATH}")
run("${WORK_DIR}/build/simmodheli_example")
run("${WORK_DIR}/build/simmodheli_monte_carlo" - 8)
