mbc_test(robot_model_test SOURCES robot_model_test.cpp LIBS mbc_controller)
mbc_test(alloc_counter_test SOURCES alloc_counter_test.cpp LIBS mbc_test_support)
