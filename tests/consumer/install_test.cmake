# The install test (ctest label `install`): installs the build into a fresh prefix, builds the
# consumer project of this folder against it with find_package alone, and compares the
# consumer's linear flutter speed of the report's wing (ModelDefinition's defaults) with the
# installed command's `linear --json` of a case file that sets nothing. Offline: everything
# comes from the build and the system's packages.
#   cmake -DBUILD_DIR=... -DWORK_DIR=... -DCXX=... [-DLAUNCHER=...] [-DPYTHON=... -DPYTHON_DIR=...]
#         -P install_test.cmake
cmake_minimum_required(VERSION 3.22)

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(output "${out}" PARENT_SCOPE)
endfunction()

set(prefix ${WORK_DIR}/prefix)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
run("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

foreach(file bin/stallflutter include/stallflutter/model/model_definition.hpp
             include/stallflutter/studies/crosscheck.hpp)
  if(NOT EXISTS ${prefix}/${file})
    message(FATAL_ERROR "cmake --install did not install ${file} into ${prefix}")
  endif()
endforeach()

set(launcher "")
if(LAUNCHER)
  set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
run("configuring the consumer" ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_LIST_DIR} -B ${WORK_DIR}/consumer
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_PREFIX_PATH=${prefix} ${launcher})
run("building the consumer" ${CMAKE_COMMAND} --build ${WORK_DIR}/consumer)

file(WRITE ${WORK_DIR}/defaults.toml "# every key at its default: the report's wing\n")
run("stallflutter linear --json" ${prefix}/bin/stallflutter linear --json ${WORK_DIR}/defaults.toml)
string(JSON expected GET "${output}" flutter_speed_m_s)
run("the consumer" ${WORK_DIR}/consumer/consumer ${expected})

if(PYTHON)
  # The installed package imports from the documented place (docs/python.md).
  run("importing the installed module" ${CMAKE_COMMAND} -E env PYTHONPATH=${prefix}/${PYTHON_DIR}
      ${PYTHON} -c "import stallflutter, sys; sys.exit(0 if stallflutter.__file__.startswith('${prefix}') else 1)")
endif()
