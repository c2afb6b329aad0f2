# aam-panel-fw: compiles a panel init sequence (firmware-config/panels/*.txt) into the firmware
# file of the kernel's panel-mipi-dbi driver. Part of the device build too, so a board can
# compile its own panel file.
add_executable(aam-panel-fw aam_panel_fw.cpp)
target_link_libraries(aam-panel-fw PRIVATE aam_player aam_output_file)
install(TARGETS aam-panel-fw RUNTIME DESTINATION bin)
