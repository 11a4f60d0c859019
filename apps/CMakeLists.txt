find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
# Case files, CSV/JSON writers and the commands: everything that touches files or the console.
file(GLOB STALLFLUTTER_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM STALLFLUTTER_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(stallflutter_cli STATIC ${STALLFLUTTER_CLI_SOURCES})
target_include_directories(stallflutter_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(stallflutter_cli PRIVATE -Wall -Wextra)
target_compile_definitions(stallflutter_cli PRIVATE STALLFLUTTER_VERSION="${PROJECT_VERSION}")
target_link_libraries(stallflutter_cli PUBLIC stallflutter_core tomlplusplus::tomlplusplus
  CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
add_executable(stallflutter main.cpp)
target_link_libraries(stallflutter PRIVATE stallflutter_cli)
# MPI (Open MPI from Debian): `mpirun -n R stallflutter study ...` across ranks (apps/study_mpi.cpp,
# the one file that includes mpi.h); without it the study runs on threads alone.
# FindMPI's C component needs the C language (the compiler is only asked about MPI's flags).
# Not under sanitizers: LeakSanitizer reports Open MPI's own allocations at exit (the MPI tests
# then skip, saying so).
include(CheckLanguage)
check_language(C)
if(CMAKE_C_COMPILER AND NOT STALLFLUTTER_SANITIZE)
  enable_language(C)
  find_package(MPI COMPONENTS C)
endif()
if(MPI_C_FOUND)
  set_source_files_properties(study_mpi.cpp PROPERTIES COMPILE_DEFINITIONS
    "STALLFLUTTER_HAVE_MPI;OMPI_SKIP_MPICXX;MPICH_SKIP_MPICXX")  # the C API from C++: no C++ bindings
  target_link_libraries(stallflutter_cli PRIVATE MPI::MPI_C)
endif()
install(TARGETS stallflutter RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
