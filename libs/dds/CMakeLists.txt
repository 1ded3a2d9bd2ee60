# chassis::dds — the vendor-neutral DDS API, with Fast DDS and Cyclone DDS
# behind it. Both vendors' type support is generated here from idl/ at build
# time (never copied by hand), each into its own include directory: the two
# generators emit headers of the same names with different contents.

find_program(FASTDDSGEN fastddsgen REQUIRED)
find_program(IDLC idlc REQUIRED)

set(gen ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(fast_out)
set(cyc_out)
set(idl_names)
foreach(idl ${CHASSIS_IDL_FILES})
  get_filename_component(n ${idl} NAME_WE)
  list(APPEND idl_names ${n})
  list(APPEND fast_out ${gen}/fastdds/${n}.cxx ${gen}/fastdds/${n}PubSubTypes.cxx)
  list(APPEND cyc_out ${gen}/cyclone/${n}.c)
endforeach()

# fastddsgen without -typeobject: a TypeInformation from Fast DDS 2.9 breaks
# Cyclone's discovery (docs/architecture.md §7). -t keeps its temp files here.
add_custom_command(
  OUTPUT ${fast_out}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}/fastdds ${gen}/fastdds-tmp
  COMMAND ${FASTDDSGEN} -replace -d ${gen}/fastdds -t ${gen}/fastdds-tmp -I ${PROJECT_SOURCE_DIR}/idl
          -I ${PROJECT_SOURCE_DIR}/idl/ros ${CHASSIS_IDL_FILES}
  DEPENDS ${CHASSIS_IDL_FILES}
  COMMENT "fastddsgen: Fast DDS type support from idl/"
  VERBATIM)

# idlc with final extensibility (XCDR1), matching Fast DDS 2.9.
set(idlc_cmds)
foreach(idl ${CHASSIS_IDL_FILES})
  list(APPEND idlc_cmds COMMAND ${IDLC} -x final -I ${PROJECT_SOURCE_DIR}/idl -I ${PROJECT_SOURCE_DIR}/idl/ros
       -o ${gen}/cyclone ${idl})
endforeach()
add_custom_command(
  OUTPUT ${cyc_out}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}/cyclone
  ${idlc_cmds}
  DEPENDS ${CHASSIS_IDL_FILES}
  COMMENT "idlc: Cyclone DDS type support from idl/"
  VERBATIM)

foreach(vendor fastdds cyclone)
  add_custom_command(
    OUTPUT ${gen}/glue_${vendor}.cpp
    COMMAND Python3::Interpreter ${CHASSIS_IDLGEN} ${vendor} --out ${gen}/glue_${vendor}.cpp ${CHASSIS_IDL_FILES}
    DEPENDS ${CHASSIS_IDL_FILES} ${CHASSIS_IDLGEN}
    COMMENT "idlgen: ${vendor} glue"
    VERBATIM)
endforeach()

# Generated code compiles without the project's warning set: it is not ours.
add_library(chassis_dds_fastdds_types STATIC ${fast_out} ${gen}/glue_fastdds.cpp)
target_include_directories(chassis_dds_fastdds_types PRIVATE ${gen}/fastdds ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(chassis_dds_fastdds_types PRIVATE chassis::msg fastcdr fastrtps)
target_compile_features(chassis_dds_fastdds_types PRIVATE cxx_std_20)
set_target_properties(chassis_dds_fastdds_types PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(chassis_dds_cyclone_types STATIC ${cyc_out} ${gen}/glue_cyclone.cpp)
target_include_directories(chassis_dds_cyclone_types PRIVATE ${gen}/cyclone ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(chassis_dds_cyclone_types PRIVATE chassis::msg CycloneDDS::ddsc)
target_compile_features(chassis_dds_cyclone_types PRIVATE cxx_std_20)
set_target_properties(chassis_dds_cyclone_types PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(chassis_dds STATIC
  src/dds.cpp
  src/security.cpp
  src/fastdds/backend.cpp
  src/cyclone/backend.cpp
  src/cyclone/raw_sertype.cpp
  src/ros_names.cpp)
add_library(chassis::dds ALIAS chassis_dds)
target_include_directories(chassis_dds PUBLIC include PRIVATE src)
target_link_libraries(chassis_dds
  PUBLIC chassis::msg chassis::options
  PRIVATE chassis::core chassis_dds_fastdds_types chassis_dds_cyclone_types fastcdr fastrtps CycloneDDS::ddsc
          Threads::Threads)
target_compile_definitions(chassis_dds PRIVATE CHASSIS_DEFAULT_DEPLOY_DIR="${CHASSIS_DEPLOY_DIR}")

# DDS Security: OpenSSL checks the files (src/security.cpp); Cyclone loads
# its three builtin plugins, which Debian installs apart from libddsc, by path.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(chassis_dds PRIVATE OpenSSL::Crypto)
get_target_property(_ddsc_location CycloneDDS::ddsc LOCATION)
get_filename_component(_ddsc_dir "${_ddsc_location}" DIRECTORY)
find_library(CHASSIS_CYCLONE_SECURITY_AUTH dds_security_auth
             HINTS "${_ddsc_dir}" "${_ddsc_dir}/libddsc0debian" NO_DEFAULT_PATH)
if(NOT CHASSIS_CYCLONE_SECURITY_AUTH)
  message(FATAL_ERROR "Cyclone DDS's security plugins (libdds_security_auth) were not found next to ${_ddsc_location}; "
                      "on Debian they are in libddsc0debian")
endif()
get_filename_component(CHASSIS_CYCLONE_SECURITY_DIR "${CHASSIS_CYCLONE_SECURITY_AUTH}" DIRECTORY)
target_compile_definitions(chassis_dds PRIVATE CHASSIS_CYCLONE_SECURITY_DIR="${CHASSIS_CYCLONE_SECURITY_DIR}")
