# README.md's ```sh blocks run as written, against this build's programs.
ahrs_test(readme_test SOURCES readme_test.cpp)
foreach(t magcal ahrsd ahrsctl ahrs-emu)
  if(TARGET ${t})
    add_dependencies(readme_test ${t})
  endif()
endforeach()
