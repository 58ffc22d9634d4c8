# Table 2 of the paper reproduced: ga (core, paper preset), rls and lm on the paper's simulated
# data over many seeds. Run: build/bench/paper_table2/paper_table2 [--seeds 20]
find_package(CLI11 REQUIRED)
add_executable(paper_table2 main.cpp paper_data.cpp)
target_link_libraries(paper_table2 PRIVATE ahrs_core ahrs_app ahrs_sim ahrs_hostcal ahrs_estimators
                      CLI11::CLI11)
