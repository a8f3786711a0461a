# One library per module; see docs/architecture.md for who may include whom.
function(jetsim_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(jetsim_${name} STATIC ${ARG_SOURCES})
  target_include_directories(jetsim_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/${name}/include)
  target_link_libraries(jetsim_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()

jetsim_module(common
  SOURCES common/src/spatial.cpp
  PUBLIC_DEPS Eigen3::Eigen)

jetsim_module(model
  SOURCES model/src/robot_model.cpp model/src/loader.cpp model/src/urdf_writer.cpp
  PUBLIC_DEPS jetsim_common
  PRIVATE_DEPS urdfdom::urdfdom_model nlohmann_json::nlohmann_json)

jetsim_module(dynamics
  SOURCES dynamics/src/floating_base_dynamics.cpp
  PUBLIC_DEPS jetsim_common jetsim_model)
