# mbc plot: CSV of the log plus the sole frames from the model, then the
# figures with tools/plot/mbc_plot.py (Debian's python3 with matplotlib).
find_program(MBC_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT MBC_PYTHON3)
  set(MBC_PYTHON3 /usr/bin/python3)
endif()
add_library(mbc_plot src/plot.cpp)
target_include_directories(mbc_plot PUBLIC include)
target_link_libraries(mbc_plot PUBLIC mbc_controller mbc_export mbc_bus PRIVATE mbc_process)
target_compile_definitions(mbc_plot PRIVATE
  MBC_PYTHON3="${MBC_PYTHON3}"
  MBC_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/mbc_plot.py"
  MBC_ENVELOPE_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/mbc_envelope_plot.py"
  MBC_GROUND_ENVELOPE_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/mbc_ground_envelope_plot.py")
mbc_warnings(mbc_plot)
