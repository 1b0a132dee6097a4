# libFuzzer targets (scripts/fuzz.sh): one per input a user can hand the tool. Built with
# clang, -fsanitize=fuzzer plus the ASan/UBSan flags the top level adds, from only the
# library sources the readers need (no GL, no Embree, no sweep runner).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "SSVDAG_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
add_compile_options(-fsanitize=fuzzer-no-link)
file(GLOB _fuzz_lib_sources CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/common/*.cpp
  ${CMAKE_SOURCE_DIR}/builders/mesh/*.cpp
  ${CMAKE_SOURCE_DIR}/builders/reduce/*.cpp
  ${CMAKE_SOURCE_DIR}/builders/voxelize/*.cpp
  ${CMAKE_SOURCE_DIR}/raytrace/cpu/*.cpp)
# Every structure folder (the registry links each registered one; no list here).
file(GLOB_RECURSE _fuzz_structure_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/structures/*.cpp)
list(APPEND _fuzz_lib_sources ${_fuzz_structure_sources})
list(FILTER _fuzz_lib_sources EXCLUDE REGEX "structures/common/glsl_source\\.cpp$")
list(FILTER _fuzz_lib_sources EXCLUDE REGEX "common/machine\\.cpp$")
# The sweep config parser checks camera names against the views embedded in the binary.
add_library(ssvdag_fuzz_core STATIC ${_fuzz_lib_sources} ${CMAKE_SOURCE_DIR}/experiments/sweep_config.cpp
  ${CMAKE_SOURCE_DIR}/raytrace/render/camera.cpp ${CMAKE_SOURCE_DIR}/structures/common/glsl_source.cpp
  ${CMAKE_BINARY_DIR}/generated/embedded_sources.cpp)
target_include_directories(ssvdag_fuzz_core PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(ssvdag_fuzz_core PUBLIC Threads::Threads glm::glm nlohmann_json::nlohmann_json
  OpenMeshCore ZLIB::ZLIB libzip::zip OpenSSL::Crypto)
get_target_property(_om_inc OpenMeshCore INTERFACE_INCLUDE_DIRECTORIES)
if(_om_inc)
  target_include_directories(ssvdag_fuzz_core SYSTEM PUBLIC ${_om_inc})
endif()

function(ssvdag_fuzz_target name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ssvdag_fuzz_core)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE ${ARGN})
endfunction()

ssvdag_fuzz_target(fuzz_obj fuzz_mesh.cpp FUZZ_MESH_NAME="fuzz.obj")
ssvdag_fuzz_target(fuzz_ply fuzz_mesh.cpp FUZZ_MESH_NAME="fuzz.ply")
ssvdag_fuzz_target(fuzz_off fuzz_mesh.cpp FUZZ_MESH_NAME="fuzz.off")
ssvdag_fuzz_target(fuzz_stl fuzz_mesh.cpp FUZZ_MESH_NAME="fuzz.stl")
ssvdag_fuzz_target(fuzz_gz fuzz_mesh.cpp FUZZ_MESH_NAME="gz")
ssvdag_fuzz_target(fuzz_zip fuzz_mesh.cpp FUZZ_MESH_NAME="fuzz.zip")
ssvdag_fuzz_target(fuzz_structure fuzz_structure.cpp)
ssvdag_fuzz_target(fuzz_structure_sum fuzz_structure.cpp FUZZ_FIX_CHECKSUM=1)
ssvdag_fuzz_target(fuzz_symvox fuzz_symvox.cpp)
ssvdag_fuzz_target(fuzz_sweep_config fuzz_sweep_config.cpp)
