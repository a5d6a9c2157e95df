# Python package `conformod`: the compiled module conformod._conformod (pybind11 + NumPy) and its pure-Python
# part (python/conformod/*.py: the package's __init__ and the Dask indexer), laid out in build/python/conformod/
# so that PYTHONPATH=build/python imports the package in place. Installed into a folder on Debian's sys.path (below).
# The bindings are compiled once and linked into two flavours of the one module conformod._conformod:
# - _conformod*.so, the default: no OpenMP interposer, so importing conformod changes nothing for the other
#   libraries of the process (set_solver_tuning(True) still gives serial BLAS and the huge-page hints);
# - _conformod_inline_openmp*.so, the same module with the GOMP_parallel interposer (conformod::solver_tuning), i.e.
#   the CLI's solver. conformod/__init__.py loads it instead of the default only when CONFORMOD_SOLVER_TUNING is set
#   (and not 0) at import: the Dask workers (conformod.dask.WORKER_PROCESS_ENVIRONMENT) and whoever asks for the
#   tuning explicitly (docs/performance.md "Solver tuning"). Its interposer sees only the libraries loaded with the module
#   (Python loads extensions RTLD_LOCAL): CHOLMOD and its BLAS, not NumPy or other extensions.
add_library(conformod_python_bindings OBJECT conformod_python.cpp shape_bindings.cpp solver_bindings.cpp)
conformod_unity(conformod_python_bindings)
set_target_properties(conformod_python_bindings PROPERTIES POSITION_INDEPENDENT_CODE ON
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(conformod_python_bindings PRIVATE pybind11::module conformod::core conformod::generators
                      conformod::shape conformod::io)
target_compile_options(conformod_python_bindings PRIVATE -Wall -Wextra)
target_compile_definitions(conformod_python_bindings PRIVATE CONFORMOD_VERSION="${PROJECT_VERSION}")
# The default flavour gets the interposer too only on request (the behaviour before the second flavour existed).
option(CONFORMOD_PYTHON_SOLVER_TUNING "Link the solver-tuning OpenMP interposer into the default Python module too" OFF)
foreach(flavour conformod_python conformod_python_inline_openmp)
  pybind11_add_module(${flavour} NO_EXTRAS $<TARGET_OBJECTS:conformod_python_bindings>)
  set_target_properties(${flavour} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/conformod)
  target_link_libraries(${flavour} PRIVATE conformod::core conformod::generators conformod::shape conformod::io)
endforeach()
set_target_properties(conformod_python PROPERTIES OUTPUT_NAME _conformod)
set_target_properties(conformod_python_inline_openmp PROPERTIES OUTPUT_NAME _conformod_inline_openmp)
target_link_libraries(conformod_python_inline_openmp PRIVATE conformod::solver_tuning)
if(CONFORMOD_PYTHON_SOLVER_TUNING)
  target_link_libraries(conformod_python PRIVATE conformod::solver_tuning)
endif()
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
install(TARGETS conformod_python conformod_python_inline_openmp
        LIBRARY DESTINATION "\${_conformod_python_site}/conformod")
install(FILES ${CONFORMOD_PYTHON_SOURCES} DESTINATION "\${_conformod_python_site}/conformod")
