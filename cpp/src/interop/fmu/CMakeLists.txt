# The SimModHeli FMU (FMI 2.0 Co-Simulation) for linux64:
#   SimModHeli.so   the binary: the library's objects, SUNDIALS from Debian's static
#                   archives, libstdc++ and libgcc static; only the fmi2* functions
#                   exported (fmi2.map). Nothing is needed beyond glibc and libm.
#   SimModHeli.fmu  (target simmodheli_fmu_archive) the binary zipped with the
#                   modelDescription.xml of the default parameters and the licences.
# The Python package ships the binary (component python) and `simmodheli fmu` writes
# FMUs for any preset from it; C++ users get SimModHeli.fmu (component cpp).
add_library(simmodheli_fmu MODULE fmi2_functions.cpp $<TARGET_OBJECTS:simmodheli_objects>)
target_include_directories(simmodheli_fmu PRIVATE
  ${PROJECT_SOURCE_DIR}/third_party/fmi2
  $<TARGET_PROPERTY:simmodheli_objects,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_features(simmodheli_fmu PRIVATE cxx_std_17)
target_link_libraries(simmodheli_fmu PRIVATE Eigen3::Eigen SUNDIALS::cvode_static SUNDIALS::arkode_static)
set_target_properties(simmodheli_fmu PROPERTIES
  OUTPUT_NAME SimModHeli
  PREFIX ""
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fmu/binaries/linux64
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fmi2.map)
target_link_options(simmodheli_fmu PRIVATE
  -static-libstdc++ -static-libgcc
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/fmi2.map
  -Wl,--exclude-libs,ALL
  -Wl,--no-undefined
  -Wl,--gc-sections)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(simmodheli_fmu PRIVATE -Wall -Wextra)
endif()
install(TARGETS simmodheli_fmu LIBRARY DESTINATION simmodheli/interop/_fmu/binaries/linux64 COMPONENT python)
install(FILES licenses.txt DESTINATION simmodheli/interop/_fmu COMPONENT python)

# modelDescription.xml and resources/start_values.txt of the default parameters, written
# by the library itself.
add_executable(simmodheli_fmu_description write_model_description.cpp)
target_link_libraries(simmodheli_fmu_description PRIVATE simmodheli::simmodheli)
set(_fmu_dir ${CMAKE_CURRENT_BINARY_DIR}/fmu)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/SimModHeli.fmu
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_fmu_dir}/documentation ${_fmu_dir}/resources
  COMMAND simmodheli_fmu_description ${_fmu_dir}
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/licenses.txt ${_fmu_dir}/documentation/licenses.txt
  COMMAND ${CMAKE_COMMAND} -E rm -f ${CMAKE_CURRENT_BINARY_DIR}/SimModHeli.fmu
  COMMAND ${CMAKE_COMMAND} -E chdir ${_fmu_dir}
          ${CMAKE_COMMAND} -E tar cf ${CMAKE_CURRENT_BINARY_DIR}/SimModHeli.fmu --format=zip
          modelDescription.xml binaries/linux64/SimModHeli.so resources/start_values.txt
          documentation/licenses.txt
  DEPENDS simmodheli_fmu simmodheli_fmu_description licenses.txt
  COMMENT "Zipping SimModHeli.fmu (default parameters)"
  VERBATIM)
add_custom_target(simmodheli_fmu_archive ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/SimModHeli.fmu)
if(NOT SKBUILD)  # the wheel has the binary and `simmodheli fmu` instead
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/SimModHeli.fmu DESTINATION ${CMAKE_INSTALL_DATADIR}/simmodheli
    COMPONENT cpp)
endif()
