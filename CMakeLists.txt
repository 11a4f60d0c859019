cmake_minimum_required(VERSION 3.22)
project(stallflutter VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(STALLFLUTTER_BUILD_TESTS "Build the GoogleTest suite" ON)
option(STALLFLUTTER_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
set(STALLFLUTTER_SANITIZE "" CACHE STRING "Sanitizers, e.g. address,undefined")
option(STALLFLUTTER_FUZZ "Build the libFuzzer targets of fuzz/ (clang; everything instrumented)" OFF)

# The Python module (python/, docs/python.md): on by default where pybind11 and Python's headers
# are found, off under sanitizers (an instrumented module cannot be loaded by python3).
# Debian's interpreter, for which install-deps.sh installs numpy and pytest, before any other on
# the PATH (a pyenv shim, a virtual environment); -DPython3_EXECUTABLE=... chooses another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.8 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 2.6 CONFIG QUIET)
if(Python3_FOUND AND pybind11_FOUND AND NOT STALLFLUTTER_SANITIZE AND NOT STALLFLUTTER_FUZZ)
  set(python_default ON)
else()
  set(python_default OFF)
endif()
option(STALLFLUTTER_BUILD_PYTHON "Build the Python module stallflutter (pybind11) into build/python" ${python_default})
if(STALLFLUTTER_BUILD_PYTHON AND NOT (Python3_FOUND AND pybind11_FOUND))
  message(FATAL_ERROR "STALLFLUTTER_BUILD_PYTHON needs Python 3 with its headers (python3-dev) and pybind11 "
                      "(pybind11-dev): install them (scripts/install-deps.sh) or configure with -DSTALLFLUTTER_BUILD_PYTHON=OFF")
endif()
# The module is a shared object that links the static libraries: they are position independent.
if(STALLFLUTTER_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()
include(GNUInstallDirs)

if(STALLFLUTTER_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "STALLFLUTTER_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  set(STALLFLUTTER_SANITIZE "address,undefined")
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

if(STALLFLUTTER_SANITIZE)
  add_compile_options(-fsanitize=${STALLFLUTTER_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${STALLFLUTTER_SANITIZE})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SUNDIALS REQUIRED)
find_package(fmt REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only: Boost.Odeint

if(STALLFLUTTER_BUILD_TESTS)
  enable_testing()  # before validation/, whose add_test would otherwise be dropped
endif()
add_subdirectory(src)
add_subdirectory(apps)
add_subdirectory(validation)
if(STALLFLUTTER_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(STALLFLUTTER_FUZZ)
  add_subdirectory(fuzz)
endif()
if(STALLFLUTTER_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(STALLFLUTTER_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: bench/ is not built")
  endif()
endif()

# The CMake package: find_package(stallflutter CONFIG) gives stallflutter::<layer> (one per folder
# of src/) and stallflutter::stallflutter (all of them), their dependencies found by
# cmake/stallflutterConfig.cmake.in. Installed with the libraries, headers and the command.
include(CMakePackageConfigHelpers)
set(STALLFLUTTER_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/stallflutter)
install(EXPORT stallflutterTargets NAMESPACE stallflutter:: DESTINATION ${STALLFLUTTER_CMAKE_DIR})
configure_package_config_file(cmake/stallflutterConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/stallflutterConfig.cmake INSTALL_DESTINATION ${STALLFLUTTER_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/stallflutterConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/stallflutterConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/stallflutterConfigVersion.cmake DESTINATION ${STALLFLUTTER_CMAKE_DIR})
