mbc_test(latest_test SOURCES latest_test.cpp LIBS mbc_bus)
mbc_test(seal_test SOURCES seal_test.cpp LIBS mbc_bus)
