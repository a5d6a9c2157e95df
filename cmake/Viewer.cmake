# The viewer page (viewer/): `npm ci` when the lock file changes, then viewer/build.mjs bundles three.js and the
# page's code with esbuild into one HTML template, written as a C++ header that the CLI embeds (so an installed
# conformod needs no file beside it). Target: conformod_viewer_page (an interface library with the header).
find_program(CONFORMOD_NODE node REQUIRED)
find_program(CONFORMOD_NPM npm REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

set(VIEWER_DIR ${CMAKE_CURRENT_SOURCE_DIR}/viewer)
set(VIEWER_STAMP ${VIEWER_DIR}/node_modules/.package-lock.json)  # npm rewrites it on every install
add_custom_command(OUTPUT ${VIEWER_STAMP}
  COMMAND ${CONFORMOD_NPM} ci --no-audit --no-fund --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${VIEWER_STAMP}
  WORKING_DIRECTORY ${VIEWER_DIR}
  DEPENDS ${VIEWER_DIR}/package.json ${VIEWER_DIR}/package-lock.json
  COMMENT "viewer: npm ci")
add_custom_target(conformod_viewer_npm DEPENDS ${VIEWER_STAMP})

file(GLOB VIEWER_SOURCES CONFIGURE_DEPENDS ${VIEWER_DIR}/src/*.js ${VIEWER_DIR}/src/*.html ${VIEWER_DIR}/src/*.css)
set(VIEWER_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/conformod_viewer_page.h)
add_custom_command(OUTPUT ${VIEWER_HEADER}
  COMMAND ${CONFORMOD_NODE} ${VIEWER_DIR}/build.mjs ${VIEWER_HEADER}
  WORKING_DIRECTORY ${VIEWER_DIR}
  DEPENDS ${VIEWER_DIR}/build.mjs ${VIEWER_SOURCES} ${VIEWER_STAMP}
  COMMENT "viewer: bundling the page (esbuild)")
add_custom_target(conformod_viewer_bundle DEPENDS ${VIEWER_HEADER})

add_library(conformod_viewer_page INTERFACE)
target_include_directories(conformod_viewer_page INTERFACE ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_dependencies(conformod_viewer_page conformod_viewer_bundle)
