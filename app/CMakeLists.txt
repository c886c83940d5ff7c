# app/: the `hybeam` command: a thin main and its sub-commands.
add_executable(hybeam main.cc commands.cc arguments.cc)
hybeam_setup_target(hybeam)
target_link_libraries(hybeam hybeam_studies hybeam_coupling)
