# chassis-security: a deployment's DDS Security keystore (CA, identities,
# governance, permissions from libs/service's endpoint table), on OpenSSL.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
add_library(chassis_security_tool STATIC pki.cpp policy.cpp keystore_ops.cpp)
target_include_directories(chassis_security_tool PUBLIC .)
target_link_libraries(chassis_security_tool
  PUBLIC chassis::options chassis_launcher OpenSSL::Crypto
  PRIVATE chassis::service chassis::config chassis::core)

chassis_executable(chassis-security SOURCES main.cpp LIBS chassis_security_tool chassis::dds chassis::config chassis::service chassis::cli chassis::core)
target_compile_definitions(chassis-security PRIVATE CHASSIS_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
