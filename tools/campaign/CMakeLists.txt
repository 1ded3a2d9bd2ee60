# chassis-campaign: randomised vehicles x scenarios x controllers through
# chassis::lockstep, its report, replay, fair tuning and speed benchmark.
find_package(NLopt REQUIRED CONFIG)  # Debian's libnlopt-cxx-dev

add_library(chassis_campaign STATIC vehicle.cpp metrics.cpp stats.cpp campaign.cpp campaign_report.cpp overlay.cpp
                                    tune.cpp)
target_include_directories(chassis_campaign PUBLIC .)
target_link_libraries(chassis_campaign PUBLIC chassis_lockstep chassis::control chassis::fuzzy chassis::core
                                       PRIVATE yaml-cpp NLopt::nlopt)

chassis_executable(chassis-campaign SOURCES main.cpp LIBS chassis_campaign chassis::cli chassis::core)
target_compile_definitions(chassis-campaign PRIVATE CHASSIS_DEPLOY_DIR="${CHASSIS_DEPLOY_DIR}"
                                                    CHASSIS_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
