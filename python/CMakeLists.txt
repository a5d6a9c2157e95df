# Python package `conformod`: the compiled module conformod._conformod (pybind11 + NumPy) and its pure-Python
# part (python/conformod/*.py: the package's __init__ and the Dask indexer), laid out in build/python/conformod/
# so that PYTHONPATH=build/python imports the package in place. Installed into
# <prefix>/lib/python3.X/dist-packages/conformod, which Debian's python3 has on sys.path for /usr/local.
pybind11_add_module(conformod_python NO_EXTRAS conformod_python.cpp shape_bindings.cpp)
set_target_properties(conformod_python PROPERTIES OUTPUT_NAME _conformod
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/conformod)
target_link_libraries(conformod_python PRIVATE conformod)
target_compile_options(conformod_python PRIVATE -Wall -Wextra)
target_compile_definitions(conformod_python PRIVATE CONFORMOD_VERSION="${PROJECT_VERSION}")
file(GLOB CONFORMOD_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/conformod/*.py
     ${CMAKE_CURRENT_SOURCE_DIR}/conformod/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/conformod/py.typed)
foreach(py ${CONFORMOD_PYTHON_SOURCES})
  get_filename_component(name ${py} NAME)
  configure_file(${py} ${CMAKE_CURRENT_BINARY_DIR}/conformod/${name} COPYONLY)
endforeach()
set(CONFORMOD_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR} CACHE INTERNAL "folder holding the built package")
set(CONFORMOD_PYTHON_INSTALL_DIR
    "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the Python package (relative to the prefix)")
install(TARGETS conformod_python LIBRARY DESTINATION ${CONFORMOD_PYTHON_INSTALL_DIR}/conformod)
install(FILES ${CONFORMOD_PYTHON_SOURCES} DESTINATION ${CONFORMOD_PYTHON_INSTALL_DIR}/conformod)
