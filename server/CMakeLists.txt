# The command-line program `jetsim` (subcommands); the network service joins it in later work.
add_executable(jetsim src/main.cpp src/cmd_model.cpp src/cmd_run.cpp)
target_link_libraries(jetsim PRIVATE jetsim_model jetsim_dynamics jetsim_scenario jetsim_session nlohmann_json::nlohmann_json)
set_target_properties(jetsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
