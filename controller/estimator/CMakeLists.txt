# The floating-base state estimator (docs/estimation.md): base pose and twist
# and foot contacts from the IMU, the joint encoders and the ankle
# force/torque sensors. A library of the controller core: no LCM here.
add_library(mbc_estimator src/estimator.cpp src/estimator_params.cpp src/leg_kinematics.cpp)
target_include_directories(mbc_estimator PUBLIC include)
target_link_libraries(mbc_estimator PUBLIC mbc_controller Eigen3::Eigen PRIVATE mbc_yaml mbc_paths)
mbc_warnings(mbc_estimator)
