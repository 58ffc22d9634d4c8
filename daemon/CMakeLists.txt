# Host programs: magcal, ahrsd, ahrsctl and the host calibration library they share.
foreach(dir hostcal magcal ahrsd ahrsctl)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
