# The one model library (docs/model.md): robot files, and the URDF checked
# and resolved against one (legs, soles, locked joints, model order). The
# controller and the simulator both build their trees from it.
add_library(mbc_models src/robot_file.cpp src/robot_description.cpp)
target_include_directories(mbc_models PUBLIC include)
target_include_directories(mbc_models SYSTEM PRIVATE ${TINYXML_INCLUDE_DIR})
target_link_libraries(mbc_models
  PUBLIC Eigen3::Eigen urdfdom::urdfdom_model
  PRIVATE mbc_yaml ${TINYXML_LIBRARY} mbc_paths)
target_compile_definitions(mbc_models PRIVATE TIXML_USE_STL MBC_VENV="${MBC_VENV}")
mbc_warnings(mbc_models)
