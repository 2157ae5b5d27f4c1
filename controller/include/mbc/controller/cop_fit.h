#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>

#include <Eigen/Core>

#include "mbc/controller/bounded_lsq.h"
#include "mbc/controller/robot_model.h"

namespace mbc {

/// Which solver computes the CoP fit (the `cop_solver` option).
enum class CopSolver : std::uint8_t {
  kCeres,      ///< Ceres bounded trust region, then (by default) an exact active-set finish
  kActiveSet,  ///< BoundedLsq alone
};

/// Settings of the Ceres backend (mirrors the ceres::Solver::Options used).
struct CopCeresOptions {
  enum class LinearSolver : std::uint8_t { kDenseQr, kDenseNormalCholesky };
  enum class TrustRegion : std::uint8_t { kLevenbergMarquardt, kDogleg };
  LinearSolver linear_solver = LinearSolver::kDenseQr;
  TrustRegion trust_region = TrustRegion::kLevenbergMarquardt;
  int max_iterations = 10;  ///< Ceres' default is 50; with the polish 10 is as exact and faster
  double function_tolerance = 1e-6;  ///< Ceres' defaults
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  /// Ceres' line search along the projected path after a bounded trust-region
  /// step (max_num_line_search_step_size_iterations = 20 when on, 0 when off).
  /// Measured: same iterates and results, three times the time; off by default.
  bool projected_line_search = false;
  /// Finish Ceres' point with BoundedLsq::SolveFrom (active-set polish). Without
  /// it Ceres' projected steps stop short of the constrained optimum whenever a
  /// bound is active (docs/solvers.md).
  bool polish = true;
};

/// Geometry of one foot for Eq. (12): the sole rectangle, centred on the sole
/// frame, and the sole origin in the ankle frame (the axes are parallel).
struct CopFootGeometry {
  Eigen::Vector3d p_AS_A{0.02, 0.0, -0.08};  ///< ankle -> sole centre, ankle axes [m]
  double sole_length = 0.22;                 ///< along sole x [m]
  double sole_width = 0.12;                  ///< along sole y [m]
};

struct CopFitParams {
  std::array<CopFootGeometry, kNumFeet> feet;  ///< index(Foot): left = 0, right = 1
  double epsilon = 0.01;                       ///< weight of ||eta - eta_d||, Eq. (13)
  double min_normal_force = 1e-3;              ///< a foot with less normal force is unloaded [N]
  /// |tau_n| <= mu f_z r: the paper writes |tau_n| < mu f_z, which needs a
  /// length to be a moment; r = 1 m reproduces it literally [m].
  double torsion_radius = 1.0;
  double kkt_tolerance = 1e-6;  ///< on the gradient of 1/2 (Eq. 13 cost)
  CopSolver solver = CopSolver::kCeres;
  CopCeresOptions ceres;
  int max_active_set_iterations = 64;

  /// Geometry from the model's feet (X_AS translation, sole size).
  static CopFitParams FromModel(const RobotModel& model);

  /// The bound on a foot's normal moment, |tau_n| <= mu f_z r (Fig. 6, with
  /// r = torsion_radius), for friction coefficient mu and normal force f_z [N];
  /// 0 when f_z <= 0 [N m]. The one formula for it: the CoP fit's bounds and
  /// the single-support strategy blend both use it.
  double NormalMomentLimit(double mu, double f_z) const {
    return mu * std::max(f_z, 0.0) * torsion_radius;
  }
};

/// One foot's input: its fixed ground reaction force and orientation.
struct CopFootInput {
  bool in_contact = false;
  Eigen::Vector3d f_W = Eigen::Vector3d::Zero();       ///< force on the foot, world axes [N]
  Eigen::Matrix3d R_WS = Eigen::Matrix3d::Identity();  ///< sole (= ankle) axes -> world
  double mu = 0.8;                                     ///< friction coefficient
};

struct CopFitInput {
  std::array<CopFootInput, kNumFeet> feet;
  /// k̇m,d = k̇d - k̇f, the angular-momentum rate the ankle torques should make [N m].
  Eigen::Vector3d kdot_m_desired = Eigen::Vector3d::Zero();
};

enum class CopFitStatus : std::uint8_t {
  kConverged,     ///< solved and the KKT check passed
  kNotConverged,  ///< a solver stopped at its cap, or the KKT check failed
  kInvalidInput,  ///< NaN/Inf in the input; the result is zero
};

struct CopFootResult {
  bool loaded = false;
  Eigen::Vector2d cop_S = Eigen::Vector2d::Zero();   ///< d_i, CoP in the sole frame [m]
  double normal_moment = 0;                          ///< tau_n,i about the sole normal [N m]
  Eigen::Vector3d p_AC_A = Eigen::Vector3d::Zero();  ///< ankle -> CoP, ankle axes [m]
  Eigen::Vector3d ankle_torque_W = Eigen::Vector3d::Zero();  ///< tau_i, Eq. (12) [N m]
};

struct CopFitResult {
  CopFitStatus status = CopFitStatus::kInvalidInput;
  bool kkt_ok = false;       ///< KKT of Eq. (13) hold to params.kkt_tolerance
  double kkt_violation = 0;  ///< BoxKktViolation of the final eta
  int ceres_iterations = 0;  ///< Ceres trust-region steps (0 for kActiveSet)
  /// Ceres gave up (termination FAILURE, e.g. more consecutive invalid steps
  /// than it allows); the active-set finish still makes the result exact, and
  /// without the finish the fit is kNotConverged. Ceres' own report of it is
  /// silenced (glog's minloglevel is raised when a CopFit is built).
  bool ceres_failed = false;
  int active_set_iterations = 0;
  double cost = 0;  ///< ||Psi eta + c - k̇m,d||^2 + eps^2 ||eta - eta_d||^2
  /// eta = [d_l,x d_l,y tau_n,l d_r,x d_r,y tau_n,r]: left foot first (index(Foot)).
  Eigen::Matrix<double, 6, 1> eta = Eigen::Matrix<double, 6, 1>::Zero();
  std::array<CopFootResult, kNumFeet> feet;
  Eigen::Vector3d kdot_m = Eigen::Vector3d::Zero();  ///< realised tau_l + tau_r, Eq. (8) [N m]
};

/// The foot CoP and normal-moment fit of Eq. (12)-(13): given each loaded
/// foot's force, find the CoPs d_i in the soles and the normal moments tau_n,i
/// whose ankle torques best make k̇m,d, close to eta_d (zero ankle torque),
/// within the sole rectangles and |tau_n,i| <= mu f_z,i r. An unloaded foot's
/// variables are 0. The Ceres problem is built once here; Fit allocates
/// nothing with kActiveSet (Ceres allocates inside its Solve).
class CopFit {
 public:
  static constexpr int kRows = 9;  ///< 3 rows of Psi, 6 of eps I
  static constexpr int kCols = 6;
  using Matrix = Eigen::Matrix<double, kRows, kCols>;
  using RowVector = Eigen::Matrix<double, kRows, 1>;
  using Eta = Eigen::Matrix<double, kCols, 1>;
  using SingleMatrix = Eigen::Matrix<double, 6, 3>;  ///< single support: Psi_i over eps I
  using SingleRowVector = Eigen::Matrix<double, 6, 1>;
  using SingleEta = Eigen::Matrix<double, 3, 1>;

  /// Throws std::invalid_argument naming a bad parameter (non-positive sole
  /// size, epsilon or KKT tolerance, an ankle not above its sole, bad Ceres options).
  explicit CopFit(const CopFitParams& params);
  ~CopFit();
  CopFit(const CopFit&) = delete;
  CopFit& operator=(const CopFit&) = delete;

  /// Solves Eq. (13) with params().solver and writes *result.
  void Fit(const CopFitInput& input, CopFitResult* result);
  /// Same with the backend given (the benchmarks and tests compare them).
  void Fit(const CopFitInput& input, CopSolver solver, CopFitResult* result);

  /// Replaces the Ceres settings (not allocation free; call outside the tick).
  /// Throws std::invalid_argument for settings Ceres rejects.
  void SetCeresOptions(const CopCeresOptions& options);

  /// The box-constrained problem of the last Fit: min ||C eta - d||^2,
  /// lo <= eta <= hi. Rows 0-2: Psi and k̇m,d - sum c_i; rows 3-8: eps I, eps eta_d.
  const Matrix& C() const { return C_; }
  const RowVector& d() const { return d_; }
  const Eta& lo() const { return lo_; }
  const Eta& hi() const { return hi_; }
  const Eta& eta_desired() const { return eta_d_; }
  const CopFitParams& params() const { return params_; }

 private:
  struct CeresBackend;

  bool Build(const CopFitInput& input);
  template <typename Problem, typename Mat, typename Vec, typename EtaType>
  bool SolveBox(CopSolver solver, Problem* problem, const Mat& C, const Vec& d, const EtaType& lo,
                const EtaType& hi, const EtaType& start, CopFitResult* result,
                BoundedLsq::Vector* x);
  void Finish(const CopFitInput& input, CopFitResult* result) const;

  CopFitParams params_;
  Matrix C_ = Matrix::Zero();
  RowVector d_ = RowVector::Zero();
  Eta lo_ = Eta::Zero();
  Eta hi_ = Eta::Zero();
  Eta eta_d_ = Eta::Zero();
  std::array<bool, kNumFeet> loaded_{};
  std::array<Eigen::Vector3d, kNumFeet> c_W_;  // ankle torque at d = 0, tau_n = 0
  SingleMatrix C1_ = SingleMatrix::Zero();
  SingleRowVector d1_ = SingleRowVector::Zero();
  BoundedLsq active_set_;
  BoundedLsq::Vector x_;
  BoundedLsq::Vector x1_;
  std::unique_ptr<CeresBackend> ceres_;
};

}  // namespace mbc
