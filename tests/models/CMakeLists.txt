mbc_test(robot_file_test SOURCES robot_file_test.cpp LIBS mbc_controller mbc_models mbc_yaml mbc_paths)
