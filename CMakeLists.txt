## HyBeam: hybrid pseudo-spring SPH / explicit FE for impact on metallic beams.
##
## One library per module, dependencies one way:
##   app -> studies -> coupling -> {fem, sph} -> core ;  io is used by app/coupling and
##   only reads the others through small views.
cmake_minimum_required(VERSION 3.13.4)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type (Release by default)" FORCE)
endif()

find_package(deal.II 9.4.0 QUIET
  HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR} /usr/share/deal.II /usr/lib/cmake/deal.II)
if(NOT ${deal.II_FOUND})
  message(FATAL_ERROR
    "\nHyBeam needs deal.II 9.4 or newer and could not find it.\n"
    "On Debian 12 run scripts/install-deps (installs libdeal.ii-dev), or pass "
    "-DDEAL_II_DIR=/path/to/deal.II.\n")
endif()

foreach(_feature MPI TRILINOS P4EST HDF5)
  if(NOT DEAL_II_WITH_${_feature})
    message(FATAL_ERROR
      "\nThe deal.II found at ${DEAL_II_PATH} was configured without ${_feature} "
      "(DEAL_II_WITH_${_feature}=OFF). HyBeam needs deal.II with MPI, Trilinos, "
      "p4est and HDF5, as Debian's libdeal.ii-dev provides.\n")
  endif()
endforeach()

# deal.II chooses the compiler; DEAL_II_INITIALIZE_CACHED_VARIABLES must come
# before project().
deal_ii_initialize_cached_variables()
set(CMAKE_BUILD_TYPE ${CMAKE_BUILD_TYPE} CACHE STRING "" FORCE)

project(HyBeam VERSION 0.1.0 LANGUAGES CXX C)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# VTK 9: Debian 12's libvtk9-dev cannot be installed next to python3-paraview
# (python3-vtk9 conflicts with it), and the tests need ParaView's pvbatch. So
# HyBeam builds against the VTK that comes with ParaView (paraview-dev,
# VTK 9.2), and falls back to a stand-alone VTK 9 where that is all there is.
find_package(VTK 9 QUIET COMPONENTS CommonCore CommonDataModel IOXML
  HINTS ${VTK_DIR} /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/paraview-5.11/vtk
        /usr/lib/x86_64-linux-gnu/cmake/paraview-5.11/vtk)
if(NOT VTK_FOUND)
  message(FATAL_ERROR
    "\nHyBeam needs VTK 9 (CommonCore, CommonDataModel, IOXML). On Debian 12 run "
    "scripts/install-deps (installs paraview-dev, whose VTK HyBeam uses), or pass "
    "-DVTK_DIR=/path/to/vtk/cmake.\n")
endif()
message(STATUS "VTK ${VTK_VERSION} from ${VTK_DIR}")
# Every JSON file HyBeam writes or reads (summary.json, the study results,
# case files in JSON form, read with its event parser) goes through
# nlohmann-json.
find_package(nlohmann_json 3 QUIET)
if(NOT nlohmann_json_FOUND)
  message(FATAL_ERROR
    "\nHyBeam needs nlohmann-json 3. On Debian 12 run scripts/install-deps (installs "
    "nlohmann-json3-dev), or pass -Dnlohmann_json_DIR=/path/to/its/cmake/folder.\n")
endif()
find_package(Threads REQUIRED)

option(HYBEAM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HYBEAM_BUILD_BENCHMARKS "Build the benchmarks in bench/ (needs Google Benchmark)" ON)
# Code for the build machine's own CPU (AVX2/FMA where it has them): the FE
# element loop and the material update run 15-20% faster (bench/README.md).
# The binaries then need a CPU like the build machine's; turn it off for a
# portable build. Off in sanitizer builds (no effect on what they check).
option(HYBEAM_NATIVE "Compile for the build machine's CPU (-march=native)" ON)
if(HYBEAM_NATIVE AND NOT HYBEAM_SANITIZE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native HYBEAM_HAVE_MARCH_NATIVE)
  if(NOT HYBEAM_HAVE_MARCH_NATIVE)
    message(STATUS "-march=native not supported by the compiler: HYBEAM_NATIVE has no effect")
  endif()
endif()

# Debug information. deal.II's Release flags (as Debian builds them) carry
# -g, which costs 40% of the compile time of the heavy sources (fem/fe_solver.cc:
# 161 s against 99 s with -g0 on the 2-core machine). Off: -g0 in Release.
# The sanitizer build keeps line tables (-g1) for the stack traces of its
# reports.
option(HYBEAM_DEBUG_INFO "Keep the debug information (-g) of deal.II's flags in Release builds" OFF)

# Project version and git hash for `hybeam --version`.
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
  OUTPUT_VARIABLE HYBEAM_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE
  ERROR_QUIET RESULT_VARIABLE _git_result)
if(NOT _git_result EQUAL 0 OR "${HYBEAM_GIT_HASH}" STREQUAL "")
  set(HYBEAM_GIT_HASH "unknown")
endif()
configure_file(${CMAKE_SOURCE_DIR}/include/hybeam/core/version.h.in
               ${CMAKE_BINARY_DIR}/include/hybeam/core/version.h @ONLY)

# Common compile settings for every HyBeam target.
function(hybeam_setup_target _target)
  deal_ii_setup_target(${_target})
  target_include_directories(${_target} PUBLIC
    ${CMAKE_SOURCE_DIR}/include ${CMAKE_BINARY_DIR}/include)
  target_compile_options(${_target} PRIVATE -Wall -Wextra)
  if(HYBEAM_NATIVE AND NOT HYBEAM_SANITIZE AND HYBEAM_HAVE_MARCH_NATIVE)
    target_compile_options(${_target} PRIVATE -march=native)
  endif()
  if(NOT HYBEAM_DEBUG_INFO AND NOT HYBEAM_SANITIZE AND CMAKE_BUILD_TYPE STREQUAL "Release")
    target_compile_options(${_target} PRIVATE -g0)
  endif()
  if(HYBEAM_SANITIZE)
    # Undefined behaviour stops the program (as an ASan error does) instead of
    # printing a message and going on; scripts/test-sanitize runs the tests.
    # -O1 -g1 without loop unrolling: the sanitized build compiles in less
    # than half the time of deal.II's -O2 -g -funroll-all-loops
    # (fem/fe_solver.cc: 165 s against 400 s) and keeps file and line in the
    # reports (AddressSanitizer's documentation recommends -O1).
    target_compile_options(${_target} PRIVATE -fsanitize=address,undefined
      -fno-sanitize-recover=undefined -fno-omit-frame-pointer
      -O1 -g1 -fno-unroll-loops -fno-unroll-all-loops)
    target_link_options(${_target} PUBLIC -fsanitize=address,undefined)
  endif()
endfunction()

# Layout of the build tree and of an installed tree alike: bin/hybeam and
# share/hybeam/ with the plot script of the study commands (plots.py, found
# beside the executable as ../share/hybeam/plots.py) and the ParaView render
# script (render.py). `cmake --install build --prefix DIR` installs both.
set(HYBEAM_DATA_SUBDIR share/hybeam)
foreach(_script plots.py render.py)
  configure_file(${CMAKE_SOURCE_DIR}/scripts/${_script}
                 ${CMAKE_BINARY_DIR}/${HYBEAM_DATA_SUBDIR}/${_script} COPYONLY)
endforeach()
# The installed executable keeps the run path of the libraries it was linked
# with from outside the system folders (ParaView's VTK).
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH TRUE)

add_subdirectory(core)
add_subdirectory(sph)
add_subdirectory(fem)
add_subdirectory(coupling)
add_subdirectory(io)
add_subdirectory(studies)
add_subdirectory(app)

install(TARGETS hybeam RUNTIME DESTINATION bin)
install(PROGRAMS scripts/plots.py scripts/render.py DESTINATION ${HYBEAM_DATA_SUBDIR})

enable_testing()
add_subdirectory(tests)
if(HYBEAM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
