# The physics and solver library, one static library per folder (stallflutter_<folder>), each
# linking only the folders below it (layers.txt); no file or console I/O in any of them.
# stallflutter_core is all of them, for the command line, the validation and the tests.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/layers.txt layer_lines REGEX "^[a-z_]+:")
set(all_layers "")
foreach(line ${layer_lines})
  string(REGEX MATCH "^[a-z_]+" layer "${line}")
  string(REGEX REPLACE "^[a-z_]+:[ ]*" "" below "${line}")
  separate_arguments(below)
  file(GLOB layer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cpp)
  add_library(stallflutter_${layer} STATIC ${layer_sources})
  target_include_directories(stallflutter_${layer} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/stallflutter>)
  target_compile_options(stallflutter_${layer} PRIVATE -Wall -Wextra -Wpedantic)
  target_link_libraries(stallflutter_${layer} PUBLIC Eigen3::Eigen fmt::fmt)
  foreach(dependency ${below})
    if(NOT TARGET stallflutter_${dependency})
      message(FATAL_ERROR "layers.txt: ${layer} uses '${dependency}', which is not a layer listed above it")
    endif()
    target_link_libraries(stallflutter_${layer} PUBLIC stallflutter_${dependency})
  endforeach()
  add_dependencies(stallflutter_${layer} stallflutter_layering)
  # Installed as stallflutter::<layer>, with its headers under include/stallflutter/<layer>/
  # (the same "<layer>/<header>.hpp" include paths as here).
  set_target_properties(stallflutter_${layer} PROPERTIES EXPORT_NAME ${layer})
  add_library(stallflutter::${layer} ALIAS stallflutter_${layer})
  install(DIRECTORY ${layer} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/stallflutter FILES_MATCHING PATTERN "*.hpp")
  list(APPEND all_layers stallflutter_${layer})
endforeach()

# The layering check runs before any layer compiles: an upward include fails the build.
add_custom_target(stallflutter_layering
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-layering.sh
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  COMMENT "Checking that every folder of src/ includes only the folders below it")

target_link_libraries(stallflutter_integrators PUBLIC
  SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
  SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixdense_shared
  SUNDIALS::sunnonlinsolfixedpoint_shared SUNDIALS::sunnonlinsolnewton_shared)
target_link_libraries(stallflutter_integrators PRIVATE Boost::headers)  # Boost.Odeint
target_link_libraries(stallflutter_studies PRIVATE Boost::headers)  # Boost.Random's Sobol, Boost.Math's normal

add_library(stallflutter_core INTERFACE)
target_link_libraries(stallflutter_core INTERFACE ${all_layers})
set_target_properties(stallflutter_core PROPERTIES EXPORT_NAME stallflutter)
add_library(stallflutter::stallflutter ALIAS stallflutter_core)
install(TARGETS ${all_layers} stallflutter_core EXPORT stallflutterTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
