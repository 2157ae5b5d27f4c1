#include "mbc/inspect/inspect.h"

#include <cmath>
#include <fstream>
#include <set>

#include "mbc/controller/balance_controller.h"
#include "mbc/controller/dynamics.h"

namespace mbc::inspect {
namespace {

template <class Derived>
nlohmann::json Vec(const Eigen::MatrixBase<Derived>& v) {
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) out.push_back(v(i));
  return out;
}

template <class Derived>
nlohmann::json Rows(const Eigen::MatrixBase<Derived>& m) {
  nlohmann::json out = nlohmann::json::array();
  for (int r = 0; r < m.rows(); ++r) out.push_back(Vec(m.row(r).transpose()));
  return out;
}

class StateReader {
 public:
  explicit StateReader(std::string path) : path_(std::move(path)) {}
  [[noreturn]] void Fail(const std::string& key, const std::string& problem) const {
    throw StateFileError(path_ + ": " + key + ": " + problem);
  }
  template <int N>
  Eigen::Matrix<double, N, 1> Numbers(const nlohmann::json& j, const std::string& key) const {
    if (!j.is_array() || j.size() != static_cast<size_t>(N)) {
      Fail(key, "expected a list of " + std::to_string(N) + " numbers, got " + Short(j));
    }
    Eigen::Matrix<double, N, 1> out;
    for (int i = 0; i < N; ++i) {
      if (!j[i].is_number())
        Fail(key + "[" + std::to_string(i) + "]", "not a number: " + Short(j[i]));
      out(i) = j[i].get<double>();
      if (!std::isfinite(out(i))) Fail(key + "[" + std::to_string(i) + "]", "not finite");
    }
    return out;
  }
  static std::string Short(const nlohmann::json& j) {
    std::string s = j.dump();
    return s.size() > 60 ? s.substr(0, 57) + "..." : s;
  }

 private:
  std::string path_;
};

}  // namespace

InspectState LoadInspectState(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw StateFileError(path + ": cannot open state file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw StateFileError(path + ": JSON error: " + e.what());
  }
  const StateReader r(path);
  if (!j.is_object()) r.Fail("(top level)", "expected a JSON object");
  static const std::set<std::string> kKeys = {"q", "v", "stance", "friction", "qdd", "wrenches"};
  for (const auto& [key, value] : j.items()) {
    if (kKeys.count(key) == 0) r.Fail(key, "unknown key");
  }
  if (!j.contains("q")) r.Fail("q", "missing");
  if (!j.contains("v")) r.Fail("v", "missing");
  InspectState s;
  s.q = r.Numbers<kNq>(j["q"], "q");
  s.v = r.Numbers<kNv>(j["v"], "v");
  if (s.q.segment<4>(3).norm() < 1e-6) r.Fail("q[3:7]", "base quaternion has zero norm");
  if (j.contains("stance")) {
    if (!j["stance"].is_string()) r.Fail("stance", "expected a string");
    s.stance = j["stance"].get<std::string>();
    if (s.stance != "double" && s.stance != "left" && s.stance != "right") {
      r.Fail("stance", "'" + s.stance + "': expected double, left or right");
    }
  }
  if (j.contains("friction")) {
    const nlohmann::json& fr = j["friction"];
    if (!fr.is_object()) r.Fail("friction", "expected {\"left\": mu, \"right\": mu}");
    for (const auto& [key, value] : fr.items()) {
      if (key != "left" && key != "right") r.Fail("friction." + key, "unknown key");
      if (!value.is_number() || !std::isfinite(value.get<double>()) || value.get<double>() < 0) {
        r.Fail("friction." + key, "expected a number >= 0, got " + StateReader::Short(value));
      }
      s.friction[key == "left" ? 0 : 1] = value.get<double>();
    }
  }
  if (j.contains("qdd")) s.qdd = r.Numbers<kNv>(j["qdd"], "qdd");
  for (auto& w : s.wrenches) w.setZero();
  if (j.contains("wrenches")) {
    const nlohmann::json& wr = j["wrenches"];
    if (!wr.is_object()) r.Fail("wrenches", "expected {\"left\": [6], \"right\": [6]}");
    for (const auto& [key, value] : wr.items()) {
      if (key != "left" && key != "right") r.Fail("wrenches." + key, "unknown key");
      s.wrenches[key == "left" ? 0 : 1] = r.Numbers<6>(value, "wrenches." + key);
    }
  }
  return s;
}

nlohmann::json ModelReport(const RobotModel& model) {
  nlohmann::json joints = nlohmann::json::array();
  nlohmann::json limits = nlohmann::json::array();
  for (const ModelJoint& jt : model.joints()) {
    joints.push_back(jt.name);
    limits.push_back({{"name", jt.name},
                      {"lower", jt.lower},
                      {"upper", jt.upper},
                      {"velocity", jt.velocity_limit},
                      {"effort", jt.effort_limit}});
  }
  nlohmann::json feet = nlohmann::json::object();
  for (Foot f : kFeet) {
    const ModelFoot& foot = model.foot(f);
    feet[name(f)] = {{"ankle_frame", foot.ankle_frame},
                     {"sole_frame", foot.sole_frame},
                     {"sole_size", {foot.sole_length, foot.sole_width}}};
  }
  nlohmann::json locked = nlohmann::json::object();
  for (const auto& [joint, angle] : model.locked()) locked[joint] = angle;
  return {{"urdf", model.urdf_path()},
          {"robot", model.robot_name()},
          {"name", model.name()},
          {"robot_file", model.robot_file()},
          {"locked", locked},
          {"mass", model.mass()},
          {"nq", kNq},
          {"nv", kNv},
          {"joint_names", joints},
          {"joint_limits", limits},
          {"feet", feet}};
}

nlohmann::json DynamicsReport(const RobotModel& model, const InspectState& state) {
  DynamicsWorkspace ws(model);
  UpdateKinematics(model, state.q, state.v, &ws);
  nlohmann::json feet = nlohmann::json::object();
  for (Foot f : kFeet) {
    const FootKinematics& fk = ws.feet[index(f)];
    const Eigen::Quaterniond quat(fk.X_WA.linear());
    feet[name(f)] = {{"position", Vec(fk.X_WA.translation())},
                     {"quaternion", {quat.w(), quat.x(), quat.y(), quat.z()}},
                     {"sole_position", Vec(fk.X_WS.translation())},
                     {"J", Rows(fk.J)},
                     {"Jdot_v", Vec(fk.Jdot_v)}};
  }
  nlohmann::json out = {
      {"mass", ws.mass}, {"com", Vec(ws.p_WCom)}, {"com_velocity", Vec(ws.v_WCom)},
      {"h", Vec(ws.h)},  {"A", Rows(ws.A)},       {"Adot_v", Vec(ws.Adot_v)},
      {"feet", feet}};
  if (state.qdd) {
    VelocityVector tau;
    InverseDynamics(model, *state.qdd, state.wrenches, &ws, &tau);
    out["tau"] = Vec(tau);
  }
  return out;
}

nlohmann::json TickReport(const RobotModel& model, const BalanceParams& params,
                          const InspectState& state) {
  BalanceWorkspace ws(model, params);
  BalanceInput input;
  input.q = state.q;
  input.v = state.v;
  input.contact = {state.stance != "right", state.stance != "left"};
  input.friction = state.friction;
  JointVector tau;
  ComputeBalanceTorques(model, params, input, &ws, &tau);
  return WorkspaceReport(ws, tau);
}

nlohmann::json WorkspaceReport(const BalanceWorkspace& ws, const JointVector& tau) {
  static const char* kStatus[] = {"ok", "solver_fallback", "invalid_input"};
  static const char* kSupport[] = {"double", "left", "right", "none"};
  nlohmann::json feet = nlohmann::json::object();
  for (Foot f : kFeet) {
    const FootOutput& fo = ws.feet[index(f)];
    feet[name(f)] = {{"loaded", fo.loaded},
                     {"force", Vec(fo.force_W)},
                     {"cop", Vec(fo.cop_W)},
                     {"cop_sole", Vec(fo.cop_S)},
                     {"normal_moment", fo.normal_moment},
                     {"ankle_torque", Vec(fo.ankle_torque_W)}};
  }
  nlohmann::json out = {{"status", kStatus[static_cast<int>(ws.status)]},
                        {"support", kSupport[static_cast<int>(ws.support)]},
                        {"fault_flags", ws.fault_flags},
                        {"com", Vec(ws.dynamics.p_WCom)},
                        {"com_desired", Vec(ws.p_WCom_desired)},
                        {"ldot_desired", Vec(ws.ldot_desired)},
                        {"kdot_desired", Vec(ws.kdot_desired)},
                        {"Phi", Rows(ws.Phi)},
                        {"xi", Vec(ws.xi)},
                        {"rho", Vec(ws.rho)},
                        {"nnls_iterations", ws.nnls_result.iterations},
                        {"cop_kkt_violation", ws.cop_result.kkt_violation},
                        {"feet", feet},
                        {"ldot_admissible", Vec(ws.ldot_admissible)},
                        {"kdot_admissible", Vec(ws.kdot_admissible)},
                        {"qdd", Vec(ws.qdd)},
                        {"tau_ff", Vec(ws.tau_ff)},
                        {"tau", Vec(tau)}};
  return out;
}

}  // namespace mbc::inspect
