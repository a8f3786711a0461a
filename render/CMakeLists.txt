# Offscreen renderer (issue 7): scene builder (no GL), OSMesa renderer, PNG/JPEG encoding, MP4 through an
# ffmpeg subprocess, the live renderer thread for the service, and the run-log replay reader.
# Only src/renderer_osmesa.cpp includes the OSMesa/GL headers, so OSMesa is a private dependency.
file(GLOB render_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(jetsim_render STATIC ${render_sources})
target_include_directories(jetsim_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(jetsim_render
  PUBLIC jetsim_telemetry jetsim_dynamics jetsim_model jetsim_common Threads::Threads
  PRIVATE PkgConfig::OSMESA PNG::PNG JPEG::JPEG urdfdom::urdfdom_model nlohmann_json::nlohmann_json)
target_compile_definitions(jetsim_render PRIVATE GL_GLEXT_PROTOTYPES)
