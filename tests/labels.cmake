# Run by ctest after the discovered GoogleTest lists (tests/CMakeLists.txt): tests that start a session, a
# server, a command-line program, the renderer, Bullet stepping or Ipopt on a full problem are "integration";
# the rest of the jetsim_test binaries stay "unit" (pure, each well under 1 s).

# every test of these binaries is integration, but for the suites named in the next list
set(jetsim_integration_binaries test_session test_server)
set(jetsim_unit_suites Access Protocol Foxglove)
# suites of the other binaries that are integration
set(jetsim_integration_suites
  FlightControllerClosedLoop              # closed-loop flights with the plant
  QpVsIpopt                               # hundreds of random QPs against Ipopt
  Plant PlantPerturbation BulletReport BulletLimitGating BulletLimitIslands  # seconds of Bullet physics
  ReferenceDerivatives ReferenceSolutions RefgenCli        # Ipopt on the full reference problem, the CLI
  Render LiveRenderer RenderCli           # OSMesa renders, the render CLI
  Cli                                     # the model CLI
  CampaignRunner CampaignReport CampaignCli)

foreach(binary test_common test_model test_dynamics test_sim test_fault test_control test_qp test_scenario test_telemetry
               test_session test_optim test_server test_render test_campaign_runner)
  list(FIND jetsim_integration_binaries ${binary} whole)
  foreach(name IN LISTS ${binary}_TESTS)
    string(REGEX REPLACE "\\..*$" "" suite "${name}")
    string(REGEX REPLACE "^.*/" "" suite "${suite}")  # Prefix/Suite of parameterized suites
    list(FIND jetsim_unit_suites ${suite} unit)
    list(FIND jetsim_integration_suites ${suite} listed)
    if((whole GREATER -1 AND unit EQUAL -1) OR listed GREATER -1)
      set_tests_properties("${name}" PROPERTIES LABELS integration)
    else()
      set_tests_properties("${name}" PROPERTIES LABELS unit)
    endif()
  endforeach()
endforeach()
