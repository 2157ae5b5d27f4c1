# The controller core: model, dynamics, balance controller. No LCM here.
add_library(mbc_controller
  src/balance_controller.cpp
  src/balance_params.cpp
  src/bounded_lsq.cpp
  src/cop_fit.cpp
  src/dynamics.cpp
  src/momentum.cpp
  src/nnls.cpp
  src/priority_nnls.cpp
  src/robot_model.cpp
  src/se3.cpp)
target_include_directories(mbc_controller PUBLIC include)
target_link_libraries(mbc_controller
  PUBLIC Eigen3::Eigen mbc_models
  PRIVATE Ceres::ceres mbc_yaml urdfdom::urdfdom_model mbc_paths)
mbc_warnings(mbc_controller)

# The LCM service around the core: mbc_controller_service and mbc-controller.
add_library(mbc_controller_service service/src/controller_service.cpp service/src/schema_check.cpp
  service/src/state_check.cpp)
target_include_directories(mbc_controller_service PUBLIC service/include)
target_link_libraries(mbc_controller_service PUBLIC mbc_controller mbc_estimator mbc_bus Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json)
mbc_warnings(mbc_controller_service)

add_executable(mbc-controller service/src/main.cpp)
target_link_libraries(mbc-controller PRIVATE mbc_controller_service CLI11::CLI11)
mbc_warnings(mbc-controller)

# The state estimator (docs/estimation.md), run inside mbc-controller.
add_subdirectory(estimator)
