mbc_test(robot_model_test SOURCES robot_model_test.cpp LIBS mbc_controller)
