# Browser tests of the dashboard (web/, issue 8): tests/web/dashboard.test.mjs drives headless Chromium
# (Debian's /usr/bin/chromium) with playwright-core (tests/web/package-lock.json, installed by ./test.sh)
# against a real `jetsim serve` on a free loopback port. Label "web"; screenshots go to build/artifacts/.
# RUN_SERIAL: the server, its renderer and the browser want both cores for the test's timings.
find_program(JETSIM_NODE node)
if(NOT JETSIM_NODE)
  message(STATUS "node not found: the dashboard browser test (label web) will fail until Node.js is installed")
  set(JETSIM_NODE node)
endif()
add_test(NAME web_dashboard
  COMMAND ${JETSIM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/dashboard.test.mjs
          --jetsim $<TARGET_FILE:jetsim> --root ${JETSIM_SOURCE_DIR} --artifacts ${CMAKE_BINARY_DIR}/artifacts
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(web_dashboard PROPERTIES LABELS web TIMEOUT 240 RUN_SERIAL TRUE)

# A foreign page against the service (docs/server.md "Security"): its requests and WebSocket are refused.
add_test(NAME web_foreign_origin
  COMMAND ${JETSIM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/foreign_origin.test.mjs
          --jetsim $<TARGET_FILE:jetsim> --root ${JETSIM_SOURCE_DIR}
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(web_foreign_origin PROPERTIES LABELS web TIMEOUT 120)

# The service keeps flying and a late page shows the run's past (web/README.md "History"): the default
# open-ended scenario a simulated minute on, then a finished run, each opened in headless Chromium.
add_test(NAME web_history
  COMMAND ${JETSIM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/history.test.mjs
          --jetsim $<TARGET_FILE:jetsim> --root ${JETSIM_SOURCE_DIR}
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(web_history PROPERTIES LABELS web TIMEOUT 180)

# The MCAP writer read by @mcap/core (docs/mcap.md): jetsim_mcap_sample writes a known file, McapIndexedReader and
# McapStreamReader read it back (tests/web/package-lock.json).
add_test(NAME web_mcap_read
  COMMAND ${JETSIM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/mcap_read.test.mjs --sample $<TARGET_FILE:jetsim_mcap_sample>
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(web_mcap_read PROPERTIES LABELS web TIMEOUT 60)

# The Foxglove WebSocket at /foxglove (docs/server.md "Foxglove WebSocket") with the real client library
# (@foxglove/ws-protocol over ws): channels, the telemetry rate, /tf and /scene against @foxglove/schemas, the
# fault service, a foreign Origin. RUN_SERIAL: the rate check wants the cores.
add_test(NAME web_foxglove
  COMMAND ${JETSIM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/foxglove.test.mjs
          --jetsim $<TARGET_FILE:jetsim> --root ${JETSIM_SOURCE_DIR}
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(web_foxglove PROPERTIES LABELS web TIMEOUT 120 RUN_SERIAL TRUE)

# run.mcap of a paper run read by @mcap/core (docs/mcap.md "Recordings"): schemas, one /telemetry message per
# log.csv row, increasing timestamps, /tf and /scene against @foxglove/schemas, the events, --no-mcap.
add_test(NAME web_mcap_run
  COMMAND ${JETSIM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/mcap_run.test.mjs --jetsim $<TARGET_FILE:jetsim>
          --root ${JETSIM_SOURCE_DIR}
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(web_mcap_run PROPERTIES LABELS web TIMEOUT 120)

# The run browser (web/README.md "Run browser"): GET /api/runs and an earlier run's files and recorded frames,
# then its replay in headless Chromium without a page reload (plots, events, 3D view at the replay clock, speed).
add_test(NAME web_runs
  COMMAND ${JETSIM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/runs.test.mjs --jetsim $<TARGET_FILE:jetsim>
          --root ${JETSIM_SOURCE_DIR}
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(web_runs PROPERTIES LABELS web TIMEOUT 180)
