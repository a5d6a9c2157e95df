# Python package `conformod`: the compiled module conformod._conformod (pybind11 + NumPy) and its pure-Python
# part (python/conformod/*.py: the package's __init__ and the Dask indexer), laid out in build/python/conformod/
# so that PYTHONPATH=build/python imports the package in place. Installed into a folder on Debian's sys.path (below).
pybind11_add_module(conformod_python NO_EXTRAS conformod_python.cpp shape_bindings.cpp solver_bindings.cpp)
set_target_properties(conformod_python PROPERTIES OUTPUT_NAME _conformod
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/conformod)
target_link_libraries(conformod_python PRIVATE conformod::core conformod::generators conformod::shape)
# The GOMP_parallel interposer only on request: it would take over libgomp's entry point for every library the
# extension loads (README "Solver tuning"). Without it, conformod.set_solver_tuning(True) still gives serial BLAS
# and the huge-page hints.
option(CONFORMOD_PYTHON_SOLVER_TUNING "Link the solver-tuning OpenMP interposer into the Python module" OFF)
if(CONFORMOD_PYTHON_SOLVER_TUNING)
  target_link_libraries(conformod_python PRIVATE conformod::solver_tuning)
endif()
target_compile_options(conformod_python PRIVATE -Wall -Wextra)
target_compile_definitions(conformod_python PRIVATE CONFORMOD_VERSION="${PROJECT_VERSION}")
file(GLOB CONFORMOD_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/conformod/*.py
     ${CMAKE_CURRENT_SOURCE_DIR}/conformod/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/conformod/py.typed)
foreach(py ${CONFORMOD_PYTHON_SOURCES})
  get_filename_component(name ${py} NAME)
  configure_file(${py} ${CMAKE_CURRENT_BINARY_DIR}/conformod/${name} COPYONLY)
endforeach()
set(CONFORMOD_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR} CACHE INTERNAL "folder holding the built package")
# Where `cmake --install` puts the package, relative to the prefix given at install time: Debian's python3 has
# <prefix>/lib/python3/dist-packages on sys.path for /usr and <prefix>/lib/python3.X/dist-packages for /usr/local
# (GNUInstallDirs' lib/x86_64-linux-gnu/... is on neither). CONFORMOD_PYTHON_SITE forces one folder.
set(CONFORMOD_PYTHON_VERSIONED_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE INTERNAL "site folder of prefixes other than /usr")
set(CONFORMOD_PYTHON_SITE "" CACHE STRING
    "Python package folder relative to the install prefix (empty: lib/python3/dist-packages for /usr, else lib/python3.X/dist-packages)")
if(CONFORMOD_PYTHON_SITE)
  install(CODE "set(_conformod_python_site \"${CONFORMOD_PYTHON_SITE}\")")
else()
  install(CODE "if(CMAKE_INSTALL_PREFIX STREQUAL \"/usr\")
    set(_conformod_python_site lib/python3/dist-packages)
  else()
    set(_conformod_python_site ${CONFORMOD_PYTHON_VERSIONED_DIR})
  endif()")
endif()
install(TARGETS conformod_python LIBRARY DESTINATION "\${_conformod_python_site}/conformod")
install(FILES ${CONFORMOD_PYTHON_SOURCES} DESTINATION "\${_conformod_python_site}/conformod")
