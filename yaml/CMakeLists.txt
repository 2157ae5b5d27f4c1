# The strict YAML reader of every configuration file (controller parameters,
# scenarios, push scripts, fault files): one error format, unknown keys
# refused. It knows nothing of LCM, the controller or the simulator, so both
# sides and the tools can link it.
add_library(mbc_yaml src/reader.cpp)
target_include_directories(mbc_yaml PUBLIC include)
target_link_libraries(mbc_yaml PUBLIC yaml-cpp)
mbc_warnings(mbc_yaml)
