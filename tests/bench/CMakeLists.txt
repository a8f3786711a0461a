file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(jetsim_bench ${bench_sources})
target_link_libraries(jetsim_bench PRIVATE jetsim_test_support jetsim_dynamics jetsim_qp_test_support jetsim_sim jetsim_control jetsim_fault jetsim_session jetsim_scenario jetsim_optim jetsim_render benchmark::benchmark)
set_target_properties(jetsim_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
