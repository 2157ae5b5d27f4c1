mbc_test(robot_model_test SOURCES robot_model_test.cpp LIBS mbc_controller)
mbc_test(alloc_counter_test SOURCES alloc_counter_test.cpp LIBS mbc_test_support)
mbc_test(dynamics_test SOURCES dynamics_test.cpp LIBS mbc_controller mbc_test_support)
mbc_test(dynamics_simbody_test SOURCES dynamics_simbody_test.cpp simbody_reference.cpp
  LIBS mbc_controller urdfdom::urdfdom_model SimTKsimbody SimTKmath SimTKcommon)
