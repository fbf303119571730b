# Warnings as errors on project targets only (not globally).
function(tendril_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror)
endfunction()

if(TENDRIL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# tendril_layer(NAME SOURCES ... DEPS ...): one library per layer, alias tendril::NAME.
function(tendril_layer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(tendril_${name} ${ARG_SOURCES})
  add_library(tendril::${name} ALIAS tendril_${name})
  set_target_properties(tendril_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME tendril_${name})
  target_include_directories(tendril_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(tendril_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_features(tendril_${name} PUBLIC cxx_std_20)
  tendril_warnings(tendril_${name})
  install(TARGETS tendril_${name} EXPORT tendrilTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()
