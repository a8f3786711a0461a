# The `jetsim` program: main.cpp dispatches to the subcommands, one src/cmd_<name>.cpp each (they register
# themselves, see src/commands.hpp). Libraries of later modules are linked when their targets exist.
# The simulation service (`jetsim serve`, docs/server.md): protocol, simulation thread, API and the network
# layer, and the live renderer (jetsim_render: GET /api/frame.*, /api/stream.mjpg). Beast/Asio are confined to src/service/server.cpp (its compile cost; see the stack notes).
file(GLOB service_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/service/*.cpp)
add_library(jetsim_service STATIC ${service_sources})
target_include_directories(jetsim_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(jetsim_service PUBLIC jetsim_session jetsim_scenario jetsim_render nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE Boost::headers)

file(GLOB command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cmd_*.cpp)
add_executable(jetsim src/main.cpp ${command_sources})
target_include_directories(jetsim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(jetsim PRIVATE jetsim_model jetsim_dynamics jetsim_scenario jetsim_session jetsim_campaign
  nlohmann_json::nlohmann_json)
foreach(optional_lib jetsim_optim jetsim_render jetsim_service)
  if(TARGET ${optional_lib})
    target_link_libraries(jetsim PRIVATE ${optional_lib})
  endif()
endforeach()
set_target_properties(jetsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
