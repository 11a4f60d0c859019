add_executable(stallflutter_validate validate.cpp rig.cpp strip.cpp)
target_link_libraries(stallflutter_validate PRIVATE stallflutter_core stallflutter_cli)
if(STALLFLUTTER_BUILD_TESTS)
  # Regenerates validation/REPORT.md and its figures; minutes, so only with -L validation.
  add_test(NAME validation
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/generate.sh $<TARGET_FILE:stallflutter_validate> ${PROJECT_SOURCE_DIR})
  set_tests_properties(validation PROPERTIES LABELS validation TIMEOUT 1800)
endif()
