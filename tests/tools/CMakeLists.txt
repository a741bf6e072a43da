# Tests of the tooling around lans-train (scripts/lans-sweep, scripts/lans-report), run by Debian's
# Python 3 with python3-matplotlib and python3-pandas (scripts/install-deps.sh).
set(LANS_TOOLS_PYTHON /usr/bin/python3)
set(_tools_dir ${CMAKE_CURRENT_SOURCE_DIR})

add_test(NAME tools_sweep COMMAND ${LANS_TOOLS_PYTHON} -B -m unittest -v test_sweep WORKING_DIRECTORY ${_tools_dir})
add_test(NAME tools_report COMMAND ${LANS_TOOLS_PYTHON} -B -m unittest -v test_report WORKING_DIRECTORY ${_tools_dir})
add_test(NAME tools_compare COMMAND ${LANS_TOOLS_PYTHON} -B -m unittest -v test_compare WORKING_DIRECTORY ${_tools_dir})
add_test(NAME tools_readme_results COMMAND ${LANS_TOOLS_PYTHON} -B -m unittest -v test_readme_results
         WORKING_DIRECTORY ${_tools_dir})
set_tests_properties(tools_readme_results PROPERTIES LABELS "tools" TIMEOUT 60)
set_tests_properties(tools_sweep PROPERTIES LABELS "tools" TIMEOUT 120)
set_tests_properties(tools_compare PROPERTIES LABELS "tools" TIMEOUT 120)
set_tests_properties(tools_report PROPERTIES LABELS "tools" TIMEOUT 180)
# scripts/lans-log2csv on bags written in the real formats (rosbag2 SQLite; ROS 1 via python3-rosbag).
add_test(NAME tools_log2csv COMMAND ${LANS_TOOLS_PYTHON} -B -m unittest -v test_log2csv WORKING_DIRECTORY ${_tools_dir})
set_tests_properties(tools_log2csv PROPERTIES LABELS "tools" TIMEOUT 120)
# scripts/lans-log2csv on MCAP files written by the test (chunks: none, zstd, lz4; python3-zstandard, python3-lz4).
add_test(NAME tools_mcap COMMAND ${LANS_TOOLS_PYTHON} -B -m unittest -v test_mcap WORKING_DIRECTORY ${_tools_dir})
set_tests_properties(tools_mcap PROPERTIES LABELS "tools" TIMEOUT 120)

# The tests that run lans-train. tests/ is configured before examples/, so whether the target exists
# is asked at the end of the top-level directory (the tests are registered there).
function(lans_tools_add_program_tests python tools_dir source_dir)
  if(NOT TARGET lans-train)
    return()
  endif()
  add_test(NAME tools_real_runs COMMAND ${python} -B -m unittest -v test_real_runs
           WORKING_DIRECTORY ${tools_dir})
  set_tests_properties(tools_real_runs PROPERTIES LABELS "tools" TIMEOUT 420
                       ENVIRONMENT "LANS_TRAIN=$<TARGET_FILE:lans-train>")
  # The committed schema equals the program's (with MuJoCo: the paper's spec gives the defaults).
  add_test(NAME tools_config_schema COMMAND ${python} -B -m unittest -v test_config_schema
           WORKING_DIRECTORY ${tools_dir})
  set_tests_properties(tools_config_schema PROPERTIES LABELS "tools" TIMEOUT 60
                       ENVIRONMENT "LANS_TRAIN=$<TARGET_FILE:lans-train>")
  # A real one-node Slurm cluster on localhost (munged, slurmctld, slurmd); needs root.
  add_test(NAME tools_slurm COMMAND bash ${tools_dir}/test_slurm.sh $<TARGET_FILE:lans-train> ${source_dir})
  set_tests_properties(tools_slurm PROPERTIES LABELS "tools;slurm" TIMEOUT 240)
endfunction()
# EVAL: the arguments are this directory's values, not those of the top level when the call runs.
cmake_language(EVAL CODE "cmake_language(DEFER DIRECTORY [[${PROJECT_SOURCE_DIR}]] CALL lans_tools_add_program_tests
  [[${LANS_TOOLS_PYTHON}]] [[${_tools_dir}]] [[${PROJECT_SOURCE_DIR}]])")
add_test(NAME tools_readout COMMAND ${LANS_TOOLS_PYTHON} -B -m unittest -v test_readout WORKING_DIRECTORY ${_tools_dir})
set_tests_properties(tools_readout PROPERTIES LABELS "tools" TIMEOUT 60)
