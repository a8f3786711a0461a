cmake_minimum_required(VERSION 3.25)
project(jetsim VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(JETSIM_WERROR "Treat warnings as errors (on in CI and ./test.sh)" OFF)
add_compile_options(-Wall -Wextra)
if(JETSIM_WERROR)
  add_compile_options(-Werror)
endif()

# Every dependency is found here, at the top level (imported targets are directory-scoped).
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.2 REQUIRED)
find_package(urdfdom REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil libswscale)

enable_testing()
include(GoogleTest)

# Paths the programs and tests need at run time.
set(JETSIM_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
get_filename_component(JETSIM_SHARED_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../shared ABSOLUTE)

add_subdirectory(core)
add_subdirectory(render)
add_subdirectory(server)
add_subdirectory(tests)
