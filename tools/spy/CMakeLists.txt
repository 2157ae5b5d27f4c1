# mbc spy: the real lcm-spy (Java) with the mbc types, inside a bus.
find_file(MBC_JCHART2D_JAR jchart2d.jar PATHS /usr/share/java)
if(NOT MBC_JCHART2D_JAR)
  set(MBC_JCHART2D_JAR /usr/share/java/jchart2d.jar)
endif()
if(Java_JAVA_EXECUTABLE)
  set(mbc_java ${Java_JAVA_EXECUTABLE})
else()
  set(mbc_java java)
endif()
add_library(mbc_spy src/spy.cpp)
target_include_directories(mbc_spy PUBLIC include)
target_compile_definitions(mbc_spy PRIVATE
  MBC_JAVA="${mbc_java}"
  MBC_LCM_JAR="${LCM_JAR}"
  MBC_JCHART2D_JAR="${MBC_JCHART2D_JAR}"
  MBC_TYPES_JAR="${MBC_TYPES_JAR}")
add_dependencies(mbc_spy mbc_lcmtypes_jar)
mbc_warnings(mbc_spy)
