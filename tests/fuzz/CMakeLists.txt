# libFuzzer targets for the parsers of untrusted bytes (configured with -DJETSIM_FUZZ=ON, run by scripts/fuzz.sh).
# The service's protocol and the run-log reader are compiled in directly: their libraries would bring the whole
# network layer and the OSMesa renderer.
function(jetsim_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE JETSIM_SOURCE_DIR="${JETSIM_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endfunction()

jetsim_fuzzer(fuzz_protocol
  SOURCES fuzz_protocol.cpp ${JETSIM_SOURCE_DIR}/server/src/service/protocol.cpp
  LIBS jetsim_control jetsim_signals nlohmann_json::nlohmann_json Boost::headers)
target_include_directories(fuzz_protocol PRIVATE ${JETSIM_SOURCE_DIR}/server/src/service)

jetsim_fuzzer(fuzz_scenario SOURCES fuzz_scenario.cpp LIBS jetsim_scenario)

jetsim_fuzzer(fuzz_model SOURCES fuzz_model.cpp LIBS jetsim_model)

jetsim_fuzzer(fuzz_replay
  SOURCES fuzz_replay.cpp ${JETSIM_SOURCE_DIR}/render/src/replay.cpp
  LIBS jetsim_session jetsim_model nlohmann_json::nlohmann_json)
target_include_directories(fuzz_replay PRIVATE ${JETSIM_SOURCE_DIR}/render/include)
