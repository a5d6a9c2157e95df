# Python module `conformod` (pybind11 + NumPy). Installed into <prefix>/lib/python3.X/dist-packages,
# which Debian's python3 has on sys.path for /usr/local.
pybind11_add_module(conformod_python NO_EXTRAS conformod_python.cpp)
set_target_properties(conformod_python PROPERTIES OUTPUT_NAME conformod)
target_link_libraries(conformod_python PRIVATE conformod)
target_compile_options(conformod_python PRIVATE -Wall -Wextra)
target_compile_definitions(conformod_python PRIVATE CONFORMOD_VERSION="${PROJECT_VERSION}")
set(CONFORMOD_PYTHON_INSTALL_DIR
    "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the Python module (relative to the prefix)")
install(TARGETS conformod_python LIBRARY DESTINATION ${CONFORMOD_PYTHON_INSTALL_DIR})
