# The Python module `stallflutter` (docs/python.md): the package python/stallflutter/ (its Python
# layer and type stubs) and the compiled part stallflutter/_core, thin bindings over the library
# and the case reader of apps/ (stallflutter_cli). Built into build/python, so that
# `PYTHONPATH=build/python python3 -c "import stallflutter"` works, and installed by
# `cmake --install` into <prefix>/${STALLFLUTTER_PYTHON_INSTALL_DIR}.
set(STALLFLUTTER_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Where cmake --install puts the Python package, relative to the prefix")
set(package_dir ${PROJECT_BINARY_DIR}/python/stallflutter)

pybind11_add_module(stallflutter_python MODULE module.cpp case_bindings.cpp analysis_bindings.cpp)
target_compile_options(stallflutter_python PRIVATE -Wall -Wextra)
target_link_libraries(stallflutter_python PRIVATE stallflutter_cli)
set_target_properties(stallflutter_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${package_dir})

set(python_files __init__.py __init__.pyi py.typed)
foreach(file ${python_files})
  configure_file(stallflutter/${file} ${package_dir}/${file} COPYONLY)
endforeach()

install(TARGETS stallflutter_python LIBRARY DESTINATION ${STALLFLUTTER_PYTHON_INSTALL_DIR}/stallflutter)
list(TRANSFORM python_files PREPEND ${package_dir}/)
install(FILES ${python_files} DESTINATION ${STALLFLUTTER_PYTHON_INSTALL_DIR}/stallflutter)
