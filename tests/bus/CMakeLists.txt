mbc_test(latest_test SOURCES latest_test.cpp LIBS mbc_bus)
