# GoogleTest suites (discovered by ctest) and the benchmark binary. Labels (CONTRIBUTING.md, "Tests"): unit
# (pure, each well under 1 s), integration (sessions, CLI, loopback servers, physics and solver checks that take
# seconds), campaign (seeded closed-loop batches), web (browser). labels.cmake, run by ctest after discovery,
# labels the tests of the jetsim_test binaries (ctest's LABELS only ever add, so they are set there once).
# Tests find the project's files and ../shared through these compile definitions.
function(jetsim_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} jetsim_test_support GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)  # labelled by labels.cmake
endfunction()

add_library(jetsim_test_support STATIC support/test_paths.cpp support/random_state.cpp)
target_include_directories(jetsim_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(jetsim_test_support PUBLIC jetsim_model jetsim_dynamics GTest::gtest GTest::gmock nlohmann_json::nlohmann_json)
target_compile_definitions(jetsim_test_support PRIVATE
  JETSIM_SOURCE_DIR="${JETSIM_SOURCE_DIR}" JETSIM_SHARED_DIR="${JETSIM_SHARED_DIR}"
  JETSIM_BINARY_DIR="${CMAKE_BINARY_DIR}")

# Counting malloc interposer for the no-allocation tests (one per binary)
add_library(jetsim_allocation_counter OBJECT support/allocation_counter.cpp)
target_include_directories(jetsim_allocation_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)

jetsim_test(test_common SOURCES common/test_spatial.cpp common/test_json_depth.cpp LIBS jetsim_common)
jetsim_test(test_model SOURCES model/test_loader.cpp model/test_bad_input.cpp model/test_cli.cpp LIBS jetsim_model GTest::gmock)
jetsim_test(test_dynamics
  SOURCES dynamics/test_jacobians.cpp dynamics/test_centroidal.cpp dynamics/test_mass_bias.cpp
          dynamics/test_verification.cpp dynamics/test_no_allocation.cpp
  LIBS jetsim_dynamics jetsim_allocation_counter)

file(GLOB sim_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp)
jetsim_test(test_sim SOURCES ${sim_tests} LIBS jetsim_sim jetsim_session jetsim_allocation_counter)

file(GLOB fault_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fault/*.cpp)
jetsim_test(test_fault SOURCES ${fault_tests} LIBS jetsim_fault jetsim_sim jetsim_allocation_counter)

file(GLOB control_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/control/*.cpp)
jetsim_test(test_control SOURCES ${control_tests} LIBS jetsim_control jetsim_fault jetsim_sim jetsim_session jetsim_test_support
  jetsim_allocation_counter)

# QP test problems and the Ipopt reference, shared by the qp tests and the QP benchmark
add_library(jetsim_qp_test_support STATIC qp/qp_test_problems.cpp qp/ipopt_reference.cpp)
target_include_directories(jetsim_qp_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/qp)
target_link_libraries(jetsim_qp_test_support PUBLIC jetsim_qp PRIVATE PkgConfig::IPOPT)
file(GLOB qp_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/qp/test_*.cpp)
jetsim_test(test_qp SOURCES ${qp_tests} LIBS jetsim_qp_test_support jetsim_allocation_counter)

add_subdirectory(bench)

file(GLOB scenario_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenario/*.cpp)
jetsim_test(test_scenario SOURCES ${scenario_tests} LIBS jetsim_scenario GTest::gmock)

file(GLOB telemetry_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/telemetry/test_*.cpp)
# the channel tests take their link poses from session::LinkPoses and count heap allocations
jetsim_test(test_telemetry SOURCES ${telemetry_tests} LIBS jetsim_telemetry jetsim_session jetsim_allocation_counter)
# The known MCAP file that tests/web/mcap_read.test.mjs reads with @mcap/core (docs/mcap.md).
add_executable(jetsim_mcap_sample telemetry/mcap_sample_main.cpp)
target_link_libraries(jetsim_mcap_sample PRIVATE jetsim_telemetry)

file(GLOB session_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/session/*.cpp)
jetsim_test(test_session SOURCES ${session_tests} LIBS jetsim_session jetsim_scenario GTest::gmock
  jetsim_allocation_counter)
add_dependencies(test_session jetsim)  # the CLI test runs the built program

# The paper's seeds 1-10 campaign (label "campaign"; ./test.sh runs every label).
add_executable(test_paper_campaign campaign/test_paper_campaign.cpp)
target_link_libraries(test_paper_campaign PRIVATE jetsim_session jetsim_scenario jetsim_campaign jetsim_test_support GTest::gtest_main)
gtest_discover_tests(test_paper_campaign DISCOVERY_TIMEOUT 60 PROPERTIES LABELS campaign)
# Issue 32's acceptance: the paper's two faults on MuJoCo, test seeds 2001-2040 each, survival promised by the
# lower Wilson bound (label "campaign").
add_executable(test_sim_to_sim campaign/test_sim_to_sim.cpp)
target_link_libraries(test_sim_to_sim PRIVATE jetsim_session jetsim_scenario jetsim_campaign jetsim_test_support GTest::gtest_main)
gtest_discover_tests(test_sim_to_sim DISCOVERY_TIMEOUT 60 PROPERTIES LABELS campaign)

file(GLOB optim_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/optim/*.cpp)
jetsim_test(test_optim SOURCES ${optim_tests} LIBS jetsim_optim jetsim_test_support)
add_dependencies(test_optim jetsim)  # the CLI test runs the built program

# The simulation service (jetsim serve): protocol unit tests and end-to-end tests with a real Beast client over
# loopback (tests/server/support), the docker/setup.sh package check, and the service benchmark tool.
add_library(jetsim_server_test_client STATIC server/support/client.cpp server/support/process.cpp)
target_include_directories(jetsim_server_test_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/server/support)
target_link_libraries(jetsim_server_test_client PUBLIC nlohmann_json::nlohmann_json Threads::Threads PRIVATE Boost::headers)
file(GLOB server_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/server/test_*.cpp)
jetsim_test(test_server SOURCES ${server_tests} LIBS jetsim_service jetsim_server_test_client)
add_dependencies(test_server jetsim)  # the CLI tests run the built program
add_executable(jetsim_server_bench server/bench/server_bench.cpp)
target_link_libraries(jetsim_server_bench PRIVATE jetsim_server_test_client jetsim_test_support)
set_target_properties(jetsim_server_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
add_dependencies(jetsim_server_bench jetsim)

# Renderer (issue 7): scene builder, OSMesa renders, encodings, live renderer, `jetsim render` clip and replay.
file(GLOB render_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/render/test_*.cpp)
jetsim_test(test_render SOURCES ${render_tests} render/render_test_support.cpp
  LIBS jetsim_render jetsim_scenario jetsim_session PNG::PNG GTest::gmock)
add_dependencies(test_render jetsim)  # the clip and replay tests run the built program
add_subdirectory(web)  # the dashboard in headless Chromium (label web)

# Issue 28's robustness acceptance: the paper's faults on the real URDF and with noisier sensors, test seeds
# 1001-1040, promised rates checked by their lower Wilson bound (label "campaign").
add_executable(test_robustness_acceptance campaign/test_robustness_acceptance.cpp)
target_link_libraries(test_robustness_acceptance PRIVATE jetsim_session jetsim_scenario jetsim_campaign jetsim_test_support GTest::gtest_main)
gtest_discover_tests(test_robustness_acceptance DISCOVERY_TIMEOUT 60 PROPERTIES LABELS campaign)

# Issue 29's acceptance on the engine model: healthy flights, shutdowns, partial, stuck and RPM-sensor faults, test
# seeds from 1001, promised rates checked by their lower Wilson bound (label "campaign").
add_executable(test_engine_acceptance campaign/test_engine_acceptance.cpp)
target_link_libraries(test_engine_acceptance PRIVATE jetsim_session jetsim_scenario jetsim_campaign jetsim_test_support GTest::gtest_main)
gtest_discover_tests(test_engine_acceptance DISCOVERY_TIMEOUT 60 PROPERTIES LABELS campaign)

# Closed-loop campaign of the offline post-fault references: seeds 1-10 of the paper's fault scenarios with
# references, and the left-back momentum-error comparison with/without them (label "campaign").
add_executable(test_references_campaign campaign/test_references_campaign.cpp)
target_link_libraries(test_references_campaign PRIVATE jetsim_session jetsim_scenario jetsim_campaign jetsim_test_support GTest::gtest_main)
gtest_discover_tests(test_references_campaign DISCOVERY_TIMEOUT 60 PROPERTIES LABELS campaign)

# Ground phases over seeds 1-10: the paper's fault scenarios from the ground, and the healthy landing
# (label "campaign").
add_executable(test_ground_campaign campaign/test_ground_campaign.cpp)
target_link_libraries(test_ground_campaign PRIVATE jetsim_session jetsim_scenario jetsim_campaign jetsim_test_support GTest::gtest_main)
gtest_discover_tests(test_ground_campaign DISCOVERY_TIMEOUT 60 PROPERTIES LABELS campaign)

# Campaigns (issue 9, core/campaign): campaign files, runner, resume, shards and merge, report on tiny runs
# (labels unit and integration); the reduced paper campaign through `jetsim campaign` with its gnuplot figures
# (label campaign).
jetsim_test(test_campaign_runner
  SOURCES campaign_runner/test_campaign_spec.cpp campaign_runner/test_campaign_runner.cpp campaign_runner/test_rates.cpp
          campaign_runner/test_report_detection.cpp campaign_runner/test_report_landing.cpp
          campaign_runner/test_report_engines.cpp
  LIBS jetsim_campaign GTest::gmock)
add_dependencies(test_campaign_runner jetsim)  # the CLI test runs the built program
add_executable(test_smoke_campaign campaign_runner/test_smoke_campaign.cpp)
target_link_libraries(test_smoke_campaign PRIVATE jetsim_test_support GTest::gtest_main GTest::gmock nlohmann_json::nlohmann_json)
gtest_discover_tests(test_smoke_campaign DISCOVERY_TIMEOUT 60 PROPERTIES LABELS campaign)
# docker/campaign-job.yaml without a cluster: each completion index's container command, run here with the
# reduced campaign, then the merge (python3-yaml reads the manifest).
find_program(JETSIM_PYTHON python3 REQUIRED)
add_test(NAME k8s_campaign_job
  COMMAND ${JETSIM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/campaign_runner/k8s_job_test.py
          --jetsim $<TARGET_FILE:jetsim> --root ${JETSIM_SOURCE_DIR})
set_tests_properties(k8s_campaign_job PROPERTIES LABELS campaign TIMEOUT 300)
add_dependencies(test_smoke_campaign jetsim)

# After every gtest_discover_tests of this directory: relabel the integration suites (see the top).
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/labels.cmake)

# The module rules of docs/architecture.md (scripts/check_modules.py), and a tree that breaks them.
add_test(NAME module_rules COMMAND ${JETSIM_PYTHON} ${JETSIM_SOURCE_DIR}/scripts/check_modules.py --root ${JETSIM_SOURCE_DIR})
add_test(NAME module_rules_catch_a_forbidden_include
  COMMAND ${JETSIM_PYTHON} ${JETSIM_SOURCE_DIR}/scripts/check_modules.py --root ${CMAKE_CURRENT_SOURCE_DIR}/module_rules/forbidden)
set_tests_properties(module_rules PROPERTIES LABELS unit)
set_tests_properties(module_rules_catch_a_forbidden_include PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "bad.cpp:1: common may not include model")

# docs/scenario-keys.md is the output of `jetsim keys --markdown` (the settings schema, core/scenario).
add_test(NAME scenario_keys_doc_current
  COMMAND ${JETSIM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/scenario/keys_doc_test.py $<TARGET_FILE:jetsim>
          ${JETSIM_SOURCE_DIR}/docs/scenario-keys.md)
set_tests_properties(scenario_keys_doc_current PROPERTIES LABELS integration)
