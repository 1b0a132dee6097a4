cmake_minimum_required(VERSION 3.25)
project(ssvdag VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# popcnt is on every x86-64 CPU since 2008; without it std::popcount is a libgcc call.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_compile_options(-mpopcnt)
endif()

option(SSVDAG_BUILD_TESTS "Build the unit tests" ON)
option(SSVDAG_BUILD_BENCHMARKS "Build the Google Benchmark suites" ON)

find_package(Threads REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(OpenMesh CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(libzip CONFIG REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
# Headless GL 4.5 for the ray tracer: GLVND's libOpenGL (every 4.5 core entry point) + libEGL.
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)

# Git revision baked into every result record, refreshed at each build.
set(SSVDAG_VERSION_CPP ${CMAKE_BINARY_DIR}/generated/ssvdag_version.cpp)
add_custom_target(ssvdag_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${SSVDAG_VERSION_CPP}
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/scripts/git_version.cmake
  BYPRODUCTS ${SSVDAG_VERSION_CPP})

file(GLOB_RECURSE SSVDAG_LIB_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/common/*.cpp
  ${CMAKE_SOURCE_DIR}/builders/*.cpp
  ${CMAKE_SOURCE_DIR}/structures/*.cpp
  ${CMAKE_SOURCE_DIR}/raytrace/*.cpp
  ${CMAKE_SOURCE_DIR}/experiments/*.cpp)
add_library(ssvdag_core STATIC ${SSVDAG_LIB_SOURCES} ${SSVDAG_VERSION_CPP})
add_dependencies(ssvdag_core ssvdag_version)
target_include_directories(ssvdag_core PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_options(ssvdag_core PRIVATE -Wall -Wextra -Wno-unused-parameter)
target_link_libraries(ssvdag_core PUBLIC Threads::Threads glm::glm nlohmann_json::nlohmann_json
  OpenMeshCore ZLIB::ZLIB libzip::zip OpenSSL::Crypto OpenGL::OpenGL OpenGL::EGL)
# OpenMesh's headers trip -Wextra; keep them as system headers.
get_target_property(_om_inc OpenMeshCore INTERFACE_INCLUDE_DIRECTORIES)
if(_om_inc)
  target_include_directories(ssvdag_core SYSTEM PUBLIC ${_om_inc})
endif()

add_executable(ssvdag cmd/ssvdag_main.cpp)
file(GLOB SSVDAG_CMD_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cmd/cmd_*.cpp)
target_sources(ssvdag PRIVATE ${SSVDAG_CMD_SOURCES})
target_link_libraries(ssvdag PRIVATE ssvdag_core CLI11::CLI11)
target_compile_options(ssvdag PRIVATE -Wall -Wextra)

if(SSVDAG_BUILD_TESTS)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)
  include(GoogleTest)
  file(GLOB_RECURSE SSVDAG_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*_test.cpp)
  add_executable(ssvdag_tests ${SSVDAG_TEST_SOURCES})
  target_link_libraries(ssvdag_tests PRIVATE ssvdag_core GTest::gtest GTest::gtest_main)
  target_compile_definitions(ssvdag_tests PRIVATE
    SSVDAG_SOURCE_DIR="${CMAKE_SOURCE_DIR}" SSVDAG_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(ssvdag_tests DISCOVERY_TIMEOUT 60 PROPERTIES
    ENVIRONMENT "SSVDAG_EXE=$<TARGET_FILE:ssvdag>")
  # Command-line tests drive the real executable.
  add_dependencies(ssvdag_tests ssvdag)
endif()

if(SSVDAG_BUILD_BENCHMARKS)
  find_package(benchmark CONFIG REQUIRED)
  file(GLOB SSVDAG_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/benchmarks/*_bench.cpp)
  if(SSVDAG_BENCH_SOURCES)
    add_executable(ssvdag_bench ${SSVDAG_BENCH_SOURCES})
    target_link_libraries(ssvdag_bench PRIVATE ssvdag_core benchmark::benchmark benchmark::benchmark_main)
  endif()
endif()
