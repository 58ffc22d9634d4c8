# Benchmarks and the paper's tables reproduced; see bench/README.md for the commands and figures.
foreach(dir ga_speed paper_table2 limited_rotation onboard soak)
  add_subdirectory(${dir})
endforeach()
