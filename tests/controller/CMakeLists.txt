mbc_test(robot_model_test SOURCES robot_model_test.cpp LIBS mbc_controller)
mbc_test(alloc_counter_test SOURCES alloc_counter_test.cpp LIBS mbc_test_support)
mbc_test(nnls_test SOURCES nnls_test.cpp LIBS mbc_controller mbc_test_support)
mbc_test(bounded_lsq_test SOURCES bounded_lsq_test.cpp LIBS mbc_controller mbc_test_support)
