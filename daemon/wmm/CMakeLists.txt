# The World Magnetic Model (WMM2025): field, declination and inclination at a place and date.
# The coefficient file is compiled in, so the programs need no data path at run time.
set(WMM_COF ${CMAKE_CURRENT_SOURCE_DIR}/data/WMM.COF)
set(WMM_GEN ${CMAKE_CURRENT_BINARY_DIR}/wmm_cof.cpp)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${WMM_COF})
file(READ ${WMM_COF} WMM_COF_TEXT)
file(WRITE ${WMM_GEN}.in
     "// Generated from data/WMM.COF by daemon/wmm/CMakeLists.txt.\n"
     "namespace ahrs::wmm::detail {\nextern const char kWmm2025Cof[];\n"
     "const char kWmm2025Cof[] = R\"cof(${WMM_COF_TEXT})cof\";\n}\n")
configure_file(${WMM_GEN}.in ${WMM_GEN} COPYONLY)
add_library(ahrs_wmm STATIC src/wmm.cpp src/options.cpp ${WMM_GEN})
target_include_directories(ahrs_wmm PUBLIC include)
target_link_libraries(ahrs_wmm PUBLIC ahrs_error)
