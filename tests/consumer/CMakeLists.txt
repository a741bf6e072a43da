# A downstream project consuming lans both ways: find_package after install, and add_subdirectory.
foreach(mode find_package add_subdirectory)
  add_test(NAME consumer_${mode}
    COMMAND ${CMAKE_COMMAND} -DMODE=${mode} -DLANS_SOURCE_DIR=${PROJECT_SOURCE_DIR}
      -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
  set_tests_properties(consumer_${mode} PROPERTIES LABELS "consumer" TIMEOUT 600)
endforeach()

find_program(DOXYGEN_EXECUTABLE doxygen)
if(DOXYGEN_EXECUTABLE)
  # The API docs build with zero warnings (the Doxyfile makes warnings errors).
  # Output goes to the build tree so the test never writes into the sources.
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/api)
  add_test(NAME docs_doxygen
    COMMAND sh -c "( cat Doxyfile; echo 'OUTPUT_DIRECTORY=${CMAKE_CURRENT_BINARY_DIR}/api' ) | ${DOXYGEN_EXECUTABLE} -"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(docs_doxygen PROPERTIES LABELS "docs")
endif()
