# The report front-end (web/): `npm ci` and the esbuild bundling step run at build time in the
# build tree, and the bundle (one JS file, one CSS file) is embedded into a generated C++ file
# so that `tendril` writes a complete report.html without node at run time.
#
# Sets TENDRIL_REPORT_BUNDLE_CPP (the generated source to add to tendril::app) and
# TENDRIL_REPORT_WEB_BUILT (ON when the full bundle with the 3-D replay and plots is built).
#
# TENDRIL_REPORT_WEB: AUTO (default) builds the bundle when node and npm are found, ON requires
# them, OFF embeds the tables-only fallback page (web/src/fallback.js and the plain CSS).

set(TENDRIL_REPORT_WEB AUTO CACHE STRING "Build the report front-end with node/npm (AUTO, ON, OFF)")
set_property(CACHE TENDRIL_REPORT_WEB PROPERTY STRINGS AUTO ON OFF)

set(_web_src ${PROJECT_SOURCE_DIR}/web)
set(_web_bin ${CMAKE_CURRENT_BINARY_DIR}/web)
set(TENDRIL_REPORT_BUNDLE_CPP ${CMAKE_CURRENT_BINARY_DIR}/report_bundle.cpp)
set(TENDRIL_REPORT_WEB_BUILT OFF)

if(NOT TENDRIL_REPORT_WEB STREQUAL "OFF")
  find_program(TENDRIL_NODE node)
  find_program(TENDRIL_NPM npm)
  if(TENDRIL_NODE AND TENDRIL_NPM)
    set(TENDRIL_REPORT_WEB_BUILT ON)
  elseif(TENDRIL_REPORT_WEB STREQUAL "ON")
    message(FATAL_ERROR "TENDRIL_REPORT_WEB=ON but node or npm was not found")
  else()
    message(STATUS "Report front-end: node/npm not found, report.html will have tables only")
  endif()
endif()

file(GLOB _web_sources CONFIGURE_DEPENDS ${_web_src}/src/*.js ${_web_src}/src/*.css)

if(TENDRIL_REPORT_WEB_BUILT)
  # npm ci in the build tree: the source tree stays free of node_modules.
  add_custom_command(
    OUTPUT ${_web_bin}/npm-ci.stamp
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_web_bin}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${_web_src}/package.json ${_web_src}/package-lock.json ${_web_bin}/
    COMMAND ${CMAKE_COMMAND} -E chdir ${_web_bin} ${TENDRIL_NPM} ci --no-audit --no-fund --loglevel=error
    COMMAND ${CMAKE_COMMAND} -E touch ${_web_bin}/npm-ci.stamp
    DEPENDS ${_web_src}/package.json ${_web_src}/package-lock.json
    COMMENT "Installing the report front-end packages (npm ci)"
    VERBATIM)
  add_custom_command(
    OUTPUT ${_web_bin}/dist/report.js ${_web_bin}/dist/report.css
    COMMAND ${TENDRIL_NODE} ${_web_src}/build.mjs --outdir ${_web_bin}/dist --modules ${_web_bin}/node_modules
    DEPENDS ${_web_bin}/npm-ci.stamp ${_web_src}/build.mjs ${_web_sources}
    COMMENT "Bundling the report front-end (esbuild)"
    VERBATIM)
  set(_bundle_js ${_web_bin}/dist/report.js)
  set(_bundle_css ${_web_bin}/dist/report.css)
  set(_bundle_kind full)
  set(TENDRIL_REPORT_NODE_MODULES ${_web_bin}/node_modules)
else()
  set(_bundle_js ${_web_src}/src/fallback.js)
  set(_bundle_css ${_web_src}/src/style.css)
  set(_bundle_kind fallback)
endif()

add_custom_command(
  OUTPUT ${TENDRIL_REPORT_BUNDLE_CPP}
  COMMAND ${CMAKE_COMMAND} -DJS=${_bundle_js} -DCSS=${_bundle_css} -DKIND=${_bundle_kind}
          -DOUT=${TENDRIL_REPORT_BUNDLE_CPP} -P ${_web_src}/embed.cmake
  DEPENDS ${_bundle_js} ${_bundle_css} ${_web_src}/embed.cmake
  COMMENT "Embedding the report bundle (${_bundle_kind}) into report_bundle.cpp"
  VERBATIM)

# For the browser test (tests/app): where playwright-core is installed, if it is.
if(TENDRIL_REPORT_WEB_BUILT)
  set_property(GLOBAL PROPERTY TENDRIL_REPORT_NODE_MODULES ${_web_bin}/node_modules)
  set_property(GLOBAL PROPERTY TENDRIL_REPORT_NODE_STAMP ${_web_bin}/npm-ci.stamp)
endif()
