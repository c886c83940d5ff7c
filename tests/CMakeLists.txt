# Tests, run with ctest. Labels:
#   unit      small, fast checks of one component
#   cli       the hybeam command: help, version, parameters, errors
#   cases     every cases/*/*.prm parses
#   fem, sph, coupling   physics verification of each side
#   studies   failure classifier, ballistic-limit search, sweep, compare
#   slow      full studies; not run by default (ctest -LE slow is what CI runs)
find_package(GTest REQUIRED)

add_library(hybeam_gtest_main STATIC gtest_main.cc)
hybeam_setup_target(hybeam_gtest_main)
target_link_libraries(hybeam_gtest_main GTest::gtest)

# Every tests/<label>/test_*.cc is one executable and one ctest test with
# that label. Tests run in the build tree's tests/ folder.
foreach(_label unit fem sph coupling io studies robustness)
  file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${_label}/test_*.cc)
  foreach(_src ${_tests})
    get_filename_component(_name ${_src} NAME_WE)
    add_executable(${_name} ${_src})
    hybeam_setup_target(${_name})
    target_compile_definitions(${_name} PRIVATE
      HYBEAM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      HYBEAM_BINARY_DIR="${CMAKE_BINARY_DIR}")
    target_link_libraries(${_name} hybeam_studies hybeam_coupling hybeam_gtest_main)
    set_target_properties(${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
    add_test(NAME ${_label}.${_name} COMMAND ${_name}
             WORKING_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
    set_tests_properties(${_label}.${_name} PROPERTIES LABELS ${_label})
  endforeach()
endforeach()

# Script tests of the command line: tests/cli/*.sh get HYBEAM (the binary),
# SRC (the source tree) and a scratch folder.
find_program(BASH bash REQUIRED)
file(GLOB _cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(_src ${_cli_tests})
  get_filename_component(_name ${_src} NAME_WE)
  add_test(NAME cli.${_name}
           COMMAND ${BASH} ${_src} $<TARGET_FILE:hybeam> ${CMAKE_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR}/tests/scratch/${_name})
  set_tests_properties(cli.${_name} PROPERTIES LABELS cli TIMEOUT 600)
endforeach()

# Python script tests: tests/<label>/*.py run the hybeam command on cases and
# check the physics in the results (see tests/lib/hybeam_test.py).
# Debian's python3 (with python3-matplotlib, -h5py, -numpy from apt), not a
# pyenv or venv interpreter that may come first on PATH.
if(EXISTS /usr/bin/python3 AND NOT Python3_EXECUTABLE)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
foreach(_label fem sph coupling io studies robustness slow)
  file(GLOB _scripts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${_label}/*.py)
  foreach(_src ${_scripts})
    get_filename_component(_name ${_src} NAME_WE)
    add_test(NAME ${_label}.${_name}
             COMMAND ${Python3_EXECUTABLE} ${_src} $<TARGET_FILE:hybeam> ${CMAKE_SOURCE_DIR}
                     ${CMAKE_BINARY_DIR}/tests/scratch/${_label}.${_name})
    set_tests_properties(${_label}.${_name} PROPERTIES LABELS ${_label} TIMEOUT 3000
                         SKIP_RETURN_CODE 77)
    if(_label STREQUAL "studies")
      # The study tests run two cases at once (--jobs 2).
      set_tests_properties(${_label}.${_name} PROPERTIES PROCESSORS 2)
    endif()
  endforeach()
endforeach()

# The C++ sources are formatted as .clang-format says (label unit: CI runs it).
add_test(NAME format.clang_format
         COMMAND ${BASH} ${CMAKE_CURRENT_SOURCE_DIR}/format/check_format.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(format.clang_format PROPERTIES LABELS unit)

# No function in core/, fem/, sph/, coupling/ is longer than 150 lines
# (label unit: CI runs it).
add_test(NAME format.function_length
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/format/function_length.py
                 ${CMAKE_SOURCE_DIR})
set_tests_properties(format.function_length PROPERTIES LABELS unit)

# Every case file in cases/ parses (and passes the case checks).
file(GLOB _case_files CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cases/*/*.prm)
foreach(_case ${_case_files})
  get_filename_component(_dir ${_case} DIRECTORY)
  get_filename_component(_dir_name ${_dir} NAME)
  get_filename_component(_name ${_case} NAME_WE)
  add_test(NAME cases.parse.${_dir_name}.${_name}
           COMMAND hybeam check ${_case})
  set_tests_properties(cases.parse.${_dir_name}.${_name} PROPERTIES LABELS cases)
endforeach()

# Tests that start ParaView (pvbatch under xvfb-run, pvpython) never run at
# the same time: two of them race for an X display / ParaView session in a
# parallel ctest run (io.paraview can fail next to robustness.kill9).
foreach(_t io.paraview io.render robustness.kill9)
  if(TEST ${_t})
    set_tests_properties(${_t} PROPERTIES RESOURCE_LOCK paraview)
  endif()
endforeach()

# Label `sanitize`: what scripts/test-sanitize (and so CI) runs in the
# sanitized build, `ctest -L sanitize -LE slow`. Under AddressSanitizer and
# UndefinedBehaviorSanitizer a physics run takes 4 to 20 times as long as in
# Release, and the whole suite would not fit in CI's time next to the Release
# run. So the label has every Google Test executable, the cli, robustness,
# cases, io tests and the shorter physics and studies tests; the physics
# tests below, each minutes long there, are left out (their solvers run in
# the tests that stay: the other SPH Google Tests, fuzz (FE), io.restart (all
# modes), coupling.pulse (hybrid), fem.mpi_consistency (FE on 2 ranks); the
# study drivers in studies.ballistic_limit, studies.compare and the unit
# tests of the search).
# sph.test_sph_waves (bar wave and oscillating plate, both neighbour modes)
# alone takes about 16 minutes there. The 3D FE path stays under the
# sanitizers in fem.three_d_bar; fem.three_d_cantilever (2.5 periods, about 6
# minutes there) is left out, and so is fem.taylor_bar (3D Q2 plasticity,
# 18 000 steps; the rod mesh and its curved cells stay under the sanitizers
# in cases.parse.taylor_bar.taylor_bar). robustness.kill9_restart (20 kills and
# restarts, 2.5 minutes there) checks what the write path leaves on disk; the
# sanitizers see that path in io.safe_writes, io.restart_case, io.restart and
# robustness.kill9. studies.perforation (three ballistic-limit searches)
# and fem.fragments_mpi (three FE punches, on 1, 2 and 3 ranks) are left
# out; the retirement of fragments stays under the sanitizers in
# sph.test_sph_fragments, the FE notch work in unit.test_flank_contact. `ctest -LE slow` in the sanitized build runs
# them all.
set(_not_sanitize_label
  sph.test_sph_waves
  fem.cantilever fem.clamped_beam fem.jaw_clamp fem.notched_beam_failure fem.threads
  fem.one_point_q1 fem.clamped_beam_perfectly_plastic fem.three_d_cantilever fem.taylor_bar
  fem.notch_under_striker fem.fragments_mpi coupling.notched_beam coupling.three_modes coupling.vibration
  studies.sweep_notch_depth studies.failure_modes
  studies.finished_impacts studies.compare_can_fail studies.tables_and_progress
  studies.perforation robustness.kill9_restart)
get_property(_all_tests DIRECTORY PROPERTY TESTS)
foreach(_t ${_all_tests})
  if(NOT _t IN_LIST _not_sanitize_label)
    set_property(TEST ${_t} APPEND PROPERTY LABELS sanitize)
  endif()
endforeach()

# The sanitized build (HYBEAM_SANITIZE=ON, scripts/test-sanitize): every test
# runs with these sanitizer options, so plain ctest in that folder checks the
# same way. An error, undefined behaviour or a leak aborts the program
# (SIGABRT) with the report on stderr; the test fails on that exit, or on a
# report in its output when a script test did not look at the exit code of
# the command it ran. Leaks are checked at the end of main(), before
# MPI_Finalize (hybeam::MpiSession); sanitize/lsan.supp names Open MPI's own
# allocations. Timeouts are 3 times longer (ctest's default is 1500 s); the
# fuzz test makes 100 mutated cases instead of 300 (each run starts MPI and
# deal.II, which takes 2-3 times as long there) and bounds each run to 600 s
# instead of 120 s (a truncated case file is the default case, about 10
# times slower there than in Release).
if(HYBEAM_SANITIZE)
  set(_asan "abort_on_error=1:detect_leaks=1:check_initialization_order=1:strict_init_order=1")
  set(_ubsan "print_stacktrace=1:halt_on_error=1:abort_on_error=1")
  set(_lsan "suppressions=${CMAKE_CURRENT_SOURCE_DIR}/sanitize/lsan.supp:print_suppressions=0")
  foreach(_t ${_all_tests})
    get_test_property(${_t} TIMEOUT _timeout)
    if(NOT _timeout)
      set(_timeout 1500)
    endif()
    math(EXPR _timeout "3 * ${_timeout}")
    set_tests_properties(${_t} PROPERTIES TIMEOUT ${_timeout}
      ENVIRONMENT "ASAN_OPTIONS=${_asan};UBSAN_OPTIONS=${_ubsan};LSAN_OPTIONS=${_lsan}"
      FAIL_REGULAR_EXPRESSION "ERROR: (Address|Leak)Sanitizer|: runtime error: ")
  endforeach()
  if(TEST robustness.fuzz)
    set_property(TEST robustness.fuzz APPEND PROPERTY ENVIRONMENT HYBEAM_FUZZ_RUNS=100
                 HYBEAM_FUZZ_TIMEOUT=600)
  endif()
endif()

# The study commands run their plot script with python3 from PATH, which on
# a machine with pyenv or a venv first on PATH may lack matplotlib; the tests
# give them the interpreter found above (HYBEAM_PYTHON). Appended last, after
# the sanitizer block has set ENVIRONMENT.
foreach(_t ${_all_tests})
  set_property(TEST ${_t} APPEND PROPERTY ENVIRONMENT HYBEAM_PYTHON=${Python3_EXECUTABLE})
endforeach()
