# Message schema: C++ headers, a Java jar (lcm-spy) and a Python package
# (docs/tools.md, "Logs in Python") generated at build time from the .lcm files (nothing generated is committed). The C++ string decoders get
# the lower bound on their length field that LCM 1.3.1 lacks
# (guard_string_lengths.cmake).
set(MBC_LCM_TYPES
  lcmt_robot_state
  lcmt_joint_command
  lcmt_push_request
  lcmt_controller_status
  lcmt_sim_truth
  lcmt_sensors
  lcmt_estimate
  lcmt_text_status)

set(cpp_dir ${CMAKE_CURRENT_BINARY_DIR}/cpp)
set(java_dir ${CMAKE_CURRENT_BINARY_DIR}/java)
set(lcm_files "")
set(hpp_files "")
set(java_files "")
foreach(t ${MBC_LCM_TYPES})
  list(APPEND lcm_files ${CMAKE_CURRENT_SOURCE_DIR}/${t}.lcm)
  list(APPEND hpp_files ${cpp_dir}/mbc/${t}.hpp)
  list(APPEND java_files ${java_dir}/mbc/${t}.java)
endforeach()

add_custom_command(
  OUTPUT ${hpp_files}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${cpp_dir}
  COMMAND ${LCM_GEN} -x --cpp-std c++11 --cpp-hpath ${cpp_dir} ${lcm_files}
  COMMAND ${CMAKE_COMMAND} -DDIR=${cpp_dir}/mbc
          -P ${CMAKE_CURRENT_SOURCE_DIR}/guard_string_lengths.cmake
  DEPENDS ${lcm_files} ${CMAKE_CURRENT_SOURCE_DIR}/guard_string_lengths.cmake
  COMMENT "lcm-gen: C++ message types")
add_custom_target(mbc_lcmtypes_cpp DEPENDS ${hpp_files})

add_library(mbc_lcmtypes INTERFACE)
add_dependencies(mbc_lcmtypes mbc_lcmtypes_cpp)
target_include_directories(mbc_lcmtypes SYSTEM INTERFACE ${cpp_dir})
target_link_libraries(mbc_lcmtypes INTERFACE PkgConfig::LCM)
# LCM 1.3.1 decodes doubles and floats by writing through int64_t*/int32_t*
# casts (lcm_coretypes.h); with GCC's strict aliasing at -O2/-O3 the decoded
# values of a zero-initialised message came out zero. Every user of the
# generated types compiles without that assumption.
target_compile_options(mbc_lcmtypes INTERFACE -fno-strict-aliasing)

set(MBC_TYPES_JAR ${CMAKE_BINARY_DIR}/mbc_lcmtypes.jar)
set(MBC_TYPES_JAR ${MBC_TYPES_JAR} PARENT_SCOPE)
add_custom_command(
  OUTPUT ${MBC_TYPES_JAR}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${java_dir} ${CMAKE_CURRENT_BINARY_DIR}/classes
  COMMAND ${CMAKE_COMMAND} -E make_directory ${java_dir} ${CMAKE_CURRENT_BINARY_DIR}/classes
  COMMAND ${LCM_GEN} -j --jpath ${java_dir} ${lcm_files}
  COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -cp ${LCM_JAR} -d ${CMAKE_CURRENT_BINARY_DIR}/classes ${java_files}
  COMMAND ${Java_JAR_EXECUTABLE} cf ${MBC_TYPES_JAR} -C ${CMAKE_CURRENT_BINARY_DIR}/classes .
  DEPENDS ${lcm_files}
  COMMENT "lcm-gen: Java message types for lcm-spy")
add_custom_target(mbc_lcmtypes_jar ALL DEPENDS ${MBC_TYPES_JAR})

# Python: the package `mbc` in build/python (MBC_PYTHON_TYPES_DIR), for
# reading logs with PyPI's lcm (tools/python/mbc_log.py).
set(python_dir ${CMAKE_BINARY_DIR}/python)
set(MBC_PYTHON_TYPES_DIR ${python_dir} PARENT_SCOPE)
set(py_files ${python_dir}/mbc/__init__.py)
foreach(t ${MBC_LCM_TYPES})
  list(APPEND py_files ${python_dir}/mbc/${t}.py)
endforeach()
add_custom_command(
  OUTPUT ${py_files}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${python_dir}/mbc
  COMMAND ${CMAKE_COMMAND} -E make_directory ${python_dir}
  COMMAND ${LCM_GEN} -p --ppath ${python_dir} ${lcm_files}
  DEPENDS ${lcm_files}
  COMMENT "lcm-gen: Python message types")
add_custom_target(mbc_lcmtypes_python ALL DEPENDS ${py_files})
