find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB STALLFLUTTER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(stallflutter_tests ${STALLFLUTTER_TEST_SOURCES})
target_compile_options(stallflutter_tests PRIVATE -Wall -Wextra)
target_link_libraries(stallflutter_tests PRIVATE stallflutter_core stallflutter_cli GTest::gtest_main GTest::gmock)
target_compile_definitions(stallflutter_tests PRIVATE
  STALLFLUTTER_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  STALLFLUTTER_CLI_PATH="$<TARGET_FILE:stallflutter>")
gtest_discover_tests(stallflutter_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-StudyMpiTest.*")
# The mpirun tests (tests/study_mpi_test.cpp), label mpi: ctest -L mpi runs them alone.
gtest_discover_tests(stallflutter_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "StudyMpiTest.*" PROPERTIES LABELS mpi)

# The installed package from another CMake project (tests/consumer/): label `install`. Not under
# sanitizers (the consumer is not instrumented).
if(NOT STALLFLUTTER_SANITIZE)
  set(install_test_python "")
  if(STALLFLUTTER_BUILD_PYTHON)
    set(install_test_python -DPYTHON=${Python3_EXECUTABLE} -DPYTHON_DIR=${STALLFLUTTER_PYTHON_INSTALL_DIR})
  endif()
  add_test(NAME install_and_build_a_consumer_project
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_test
            -DCXX=${CMAKE_CXX_COMPILER} -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER} ${install_test_python}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/install_test.cmake)
  set_tests_properties(install_and_build_a_consumer_project PROPERTIES LABELS install TIMEOUT 300)
endif()

# The Python module (python/, tests/python/): label `python`. Built with the test program, so that
# the README's test command (scripts/test.sh) builds and runs it. The thread test measures wall
# time: it runs alone.
if(STALLFLUTTER_BUILD_PYTHON)
  add_dependencies(stallflutter_tests stallflutter_python)
  set(python_test_environment PYTHONPATH=${PROJECT_BINARY_DIR}/python STALLFLUTTER_CLI=$<TARGET_FILE:stallflutter>
      STALLFLUTTER_SOURCE_DIR=${PROJECT_SOURCE_DIR} PYTHONDONTWRITEBYTECODE=1)
  add_test(NAME python_module_against_the_command_line
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python
            --ignore=${CMAKE_CURRENT_SOURCE_DIR}/python/test_threads.py)
  add_test(NAME python_solves_release_the_gil
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_threads.py)
  set_tests_properties(python_module_against_the_command_line python_solves_release_the_gil PROPERTIES
    LABELS python ENVIRONMENT "${python_test_environment}" TIMEOUT 600)
  set_tests_properties(python_solves_release_the_gil PROPERTIES RUN_SERIAL TRUE)
endif()
