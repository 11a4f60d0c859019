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
