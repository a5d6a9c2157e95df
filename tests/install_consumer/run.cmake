# ctest driver: install the build tree into a scratch prefix, then configure, build and run two consumers:
# one of the whole package (conformod::conformod), and one of the core alone with Cairo, SQLite, CGAL and
# nlohmann-json made invisible to it (CMAKE_DISABLE_FIND_PACKAGE_*, an empty pkg-config path), whose link line and
# ldd must show none of them. Also checks that asking for a component whose dependency is hidden fails.
# Expects BUILD_DIR, SOURCE_DIR, WORK_DIR.
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}/empty-pkgconfig")
set(prefix "${WORK_DIR}/prefix")
set(hidden -E env PKG_CONFIG_LIBDIR=${WORK_DIR}/empty-pkgconfig PKG_CONFIG_PATH= ${CMAKE_COMMAND}
    -DCMAKE_DISABLE_FIND_PACKAGE_CGAL=ON -DCMAKE_DISABLE_FIND_PACKAGE_SQLite3=ON
    -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON)

function(step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "step failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()

step(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

# The whole package, as before the split into components.
step(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/all -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release)
step(${CMAKE_COMMAND} --build ${WORK_DIR}/all)
step(${WORK_DIR}/all/consumer)
message(STATUS "conformod::conformod consumer printed: ${out}")

# The core alone, its optional dependencies hidden.
step(${CMAKE_COMMAND} ${hidden} -S ${SOURCE_DIR} -B ${WORK_DIR}/core -DCOMPONENTS=core
     -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release)
step(${CMAKE_COMMAND} --build ${WORK_DIR}/core)
file(READ ${WORK_DIR}/core/CMakeFiles/consumer.dir/link.txt link_line)
step(ldd ${WORK_DIR}/core/consumer)
set(ldd_output "${out}")
foreach(library cairo sqlite CGAL gmp mpfr)
  if(link_line MATCHES "${library}" OR ldd_output MATCHES "${library}")
    message(FATAL_ERROR "the core consumer links ${library}:\n${link_line}\n${ldd_output}")
  endif()
endforeach()
step(${WORK_DIR}/core/consumer)
message(STATUS "conformod::core consumer printed: ${out}")

# The hiding is real: the same configure asking for shape, io or render must fail.
foreach(component shape io render generators)
  execute_process(COMMAND ${CMAKE_COMMAND} ${hidden} -S ${SOURCE_DIR} -B ${WORK_DIR}/${component}
                  -DCOMPONENTS=${component} -DCMAKE_PREFIX_PATH=${prefix}
                  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
  if(rc EQUAL 0)
    message(FATAL_ERROR "find_package(conformod COMPONENTS ${component}) succeeded with its dependencies hidden")
  endif()
endforeach()
