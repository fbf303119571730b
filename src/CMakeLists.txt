# One target per layer (DESIGN.md); a layer folder joins the build when it has a CMakeLists.txt.
foreach(layer math model kinematics statics hal sim control sensing app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt)
    add_subdirectory(${layer})
  endif()
endforeach()
add_subdirectory(testing)
