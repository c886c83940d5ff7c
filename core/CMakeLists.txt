# core/: what every module shares: parameters, exceptions, the material-point
# update (EOS, J2/Johnson-Cook, damage), geometry, the rigid striker, time
# control and energy bookkeeping. Never includes deal.II FE classes.
file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/material/*.cc)
# The material's fast path (series from the solver memory, SIMD lanes):
# core/material/fast/, tested against the reference path
# (tests/unit/test_material_fast.cc). Off: the reference path only.
option(HYBEAM_MATERIAL_FAST "Build the fast material update (core/material/fast/)" ON)
if(HYBEAM_MATERIAL_FAST)
  file(GLOB _fast_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/material/fast/*.cc)
  list(APPEND _sources ${_fast_sources})
endif()
# The material presets (data/materials/*.prm), embedded.
include(${CMAKE_SOURCE_DIR}/data/materials/embed.cmake)
hybeam_embed_material_presets(${CMAKE_CURRENT_BINARY_DIR}/material_presets.cc)
list(APPEND _sources ${CMAKE_CURRENT_BINARY_DIR}/material_presets.cc)
add_library(hybeam_core ${_sources})
hybeam_setup_target(hybeam_core)
target_compile_definitions(hybeam_core PRIVATE HYBEAM_MATERIAL_FAST=$<BOOL:${HYBEAM_MATERIAL_FAST}>)
target_link_libraries(hybeam_core Eigen3::Eigen Threads::Threads nlohmann_json::nlohmann_json)
