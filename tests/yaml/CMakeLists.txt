mbc_test(yaml_reader_test SOURCES reader_test.cpp LIBS mbc_yaml)
