# Host programs: magcal, ahrsd, ahrsctl and the host libraries they share.
#   hostcal     CSV/dataset I/O, unit conversion, JSON results, shared by magcal and the daemon
#   estimators  RLS and Levenberg-Marquardt (Eigen)
#   fastga      the host's fast, bit-identical GA fitness kernel
foreach(dir hostcal estimators fastga magcal ahrsd ahrsctl)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
