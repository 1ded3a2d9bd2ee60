# chassis::msg: the message types of idl/ as plain C++ structs, generated at
# build time by tools/idlgen.py. Header-only and vendor-neutral: services use
# these types; the vendors' own generated code stays inside chassis::dds.

set(CHASSIS_IDL_FILES
  ${PROJECT_SOURCE_DIR}/idl/common.idl
  ${PROJECT_SOURCE_DIR}/idl/control.idl
  ${PROJECT_SOURCE_DIR}/idl/motion.idl
  ${PROJECT_SOURCE_DIR}/idl/operator.idl
  ${PROJECT_SOURCE_DIR}/idl/system.idl
  ${PROJECT_SOURCE_DIR}/idl/recorder.idl
  ${PROJECT_SOURCE_DIR}/idl/health.idl
  ${PROJECT_SOURCE_DIR}/idl/sensor.idl
  # ROS 2 messages under their DDS names (idl/ros/builtin_interfaces.idl)
  ${PROJECT_SOURCE_DIR}/idl/ros/builtin_interfaces.idl
  ${PROJECT_SOURCE_DIR}/idl/ros/std_msgs.idl
  ${PROJECT_SOURCE_DIR}/idl/ros/geometry_msgs.idl
  ${PROJECT_SOURCE_DIR}/idl/ros/nav_msgs.idl
  ${PROJECT_SOURCE_DIR}/idl/ros/sensor_msgs.idl
  ${PROJECT_SOURCE_DIR}/idl/ros/tf2_msgs.idl
  ${PROJECT_SOURCE_DIR}/idl/ros/diagnostic_msgs.idl
  CACHE INTERNAL "The project's IDL files")
set(CHASSIS_IDLGEN ${PROJECT_SOURCE_DIR}/tools/idlgen.py CACHE INTERNAL "")

set(gen ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${gen}/chassis/msg/types.hpp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}/chassis/msg
  COMMAND Python3::Interpreter ${CHASSIS_IDLGEN} types --out ${gen}/chassis/msg/types.hpp ${CHASSIS_IDL_FILES}
  DEPENDS ${CHASSIS_IDL_FILES} ${CHASSIS_IDLGEN}
  COMMENT "Generating vendor-neutral message types from idl/"
  VERBATIM)
add_custom_target(chassis_msg_generate DEPENDS ${gen}/chassis/msg/types.hpp)

add_library(chassis_msg INTERFACE)
add_library(chassis::msg ALIAS chassis_msg)
add_dependencies(chassis_msg chassis_msg_generate)
target_include_directories(chassis_msg INTERFACE include ${gen})
target_link_libraries(chassis_msg INTERFACE chassis::options)
