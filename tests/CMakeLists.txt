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
# the same time: two of them raced for an X display / ParaView session in a
# parallel ctest run (io.paraview failed once next to robustness.kill9).
foreach(_t io.paraview robustness.kill9)
  if(TEST ${_t})
    set_tests_properties(${_t} PROPERTIES RESOURCE_LOCK paraview)
  endif()
endforeach()
