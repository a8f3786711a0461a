# One library per module; see docs/architecture.md for who may include whom.
# A module's sources are every .cpp under <module>/src; its public headers live in
# <module>/include/jetsim/<module>/.
function(jetsim_module name)
  cmake_parse_arguments(ARG "" "" "PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/src/*.cpp)
  add_library(jetsim_${name} STATIC ${sources})
  target_include_directories(jetsim_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/${name}/include)
  target_link_libraries(jetsim_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()

jetsim_module(common
  PUBLIC_DEPS Eigen3::Eigen)

jetsim_module(model
  PUBLIC_DEPS jetsim_common
  PRIVATE_DEPS urdfdom::urdfdom_model nlohmann_json::nlohmann_json)

jetsim_module(dynamics
  PUBLIC_DEPS jetsim_common jetsim_model)

jetsim_module(signals
  PUBLIC_DEPS jetsim_common)

jetsim_module(sim
  PUBLIC_DEPS jetsim_common jetsim_model jetsim_signals jetsim_dynamics jetsim_qp PkgConfig::BULLET
  PRIVATE_DEPS mujoco::mujoco)

jetsim_module(qp
  PUBLIC_DEPS jetsim_common)

jetsim_module(fault
  PUBLIC_DEPS jetsim_common jetsim_model jetsim_signals)

jetsim_module(control
  PUBLIC_DEPS jetsim_common jetsim_model jetsim_signals jetsim_dynamics jetsim_qp)

jetsim_module(scenario
  PUBLIC_DEPS jetsim_common jetsim_model jetsim_signals jetsim_sim jetsim_control jetsim_fault jetsim_telemetry
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

jetsim_module(telemetry
  PUBLIC_DEPS jetsim_common jetsim_model jetsim_signals
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

jetsim_module(session
  PUBLIC_DEPS jetsim_common jetsim_model jetsim_dynamics jetsim_signals jetsim_sim jetsim_qp jetsim_control
              jetsim_fault jetsim_scenario jetsim_telemetry Threads::Threads
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

jetsim_module(optim
  PUBLIC_DEPS jetsim_common jetsim_model jetsim_dynamics
  PRIVATE_DEPS PkgConfig::IPOPT nlohmann_json::nlohmann_json)

jetsim_module(campaign
  PUBLIC_DEPS jetsim_common jetsim_scenario jetsim_session Threads::Threads
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
