#include "mbc/run/summary.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include <lcm/lcm-cpp.hpp>

#include "mbc/bus/channels.h"
#include "mbc/bus/inbox.h"
#include "mbc/controller/dynamics.h"
#include "mbc/lcmt_controller_status.hpp"
#include "mbc/lcmt_estimate.hpp"
#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_robot_state.hpp"
#include "mbc/lcmt_sim_truth.hpp"

namespace mbc::run {
namespace {

constexpr double kSettleThreshold_m = 0.01;

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<size_t>(std::lround(q * static_cast<double>(v.size() - 1)));
  return v[std::min(i, v.size() - 1)];
}

/// What the estimation grade needs of one seq.
struct EstimationSample {
  bool have_state = false, have_truth = false, have_estimate = false;
  double t = 0;                                      // [s]
  Eigen::Vector3d p_true = Eigen::Vector3d::Zero();  // base position, MBC_STATE
  Eigen::Quaterniond q_true = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_true = Eigen::Vector3d::Zero();  // base origin velocity
  std::array<bool, 2> loaded{false, false};          // MBC_SIM_TRUTH foot_loaded
  Eigen::Vector3d p_est = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_est = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_est = Eigen::Vector3d::Zero();
  std::array<bool, 2> contact{false, false};  // MBC_ESTIMATE contact
  bool healthy = false;
};

/// A contact onset of the estimate is matched to a truth onset of the same
/// foot at most this much earlier [s].
constexpr double kContactMatchWindow_s = 0.1;

/// One graded state: the simulator's CoM and the point the controller
/// wanted it at, horizontal [m].
struct ComPair {
  std::int64_t seq;
  double t, truth_x, truth_y, desired_x, desired_y;
};

/// The CoM error (t, horizontal distance) of each pair. On the true state
/// the desired point is in the simulator's world. On an estimate it is in
/// the estimate's, whose origin and yaw are its start's (docs/estimation.md):
/// the desired points are carried into the simulator's world by the yaw and
/// the offset between the estimated and the true base at the first healthy
/// estimate (from then on a drift of the estimate is the controller's error
/// too, as it is on a robot), and the samples before it (the posture hold)
/// are not graded. A run whose estimate never became healthy is graded
/// unaligned.
std::vector<std::pair<double, double>> AlignedComError(
    const std::vector<ComPair>& pairs, const std::map<std::int64_t, EstimationSample>& estimation,
    bool have_estimate) {
  std::vector<std::pair<double, double>> out;
  out.reserve(pairs.size());
  std::int64_t from_seq = std::numeric_limits<std::int64_t>::min();
  Eigen::Matrix2d R = Eigen::Matrix2d::Identity();
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
  bool aligned = false;
  if (have_estimate) {
    for (const auto& [seq, e] : estimation) {
      if (!e.have_estimate || !e.have_state || !e.healthy) continue;
      // The yaw of R_true R_est^T about the vertical, both worlds' z being up.
      const Eigen::Matrix3d D =
          (e.q_true.normalized() * e.q_est.normalized().conjugate()).toRotationMatrix();
      const double yaw = std::atan2(D(1, 0) - D(0, 1), D(0, 0) + D(1, 1));
      R << std::cos(yaw), -std::sin(yaw), std::sin(yaw), std::cos(yaw);
      offset = e.p_true.head<2>() - R * e.p_est.head<2>();
      from_seq = seq;
      aligned = true;
      break;
    }
  }
  for (const ComPair& c : pairs) {
    if (!aligned) {
      out.emplace_back(c.t, std::hypot(c.truth_x - c.desired_x, c.truth_y - c.desired_y));
      continue;
    }
    if (c.seq < from_seq) continue;
    const Eigen::Vector2d d = R * Eigen::Vector2d(c.desired_x, c.desired_y) + offset;
    out.emplace_back(c.t, std::hypot(c.truth_x - d.x(), c.truth_y - d.y()));
  }
  return out;
}

/// The summary's "estimation" object: the controller's published estimate
/// (MBC_ESTIMATE) against the simulator's exact base state (MBC_STATE) and
/// its contacts (MBC_SIM_TRUTH), seq by seq. Positions are compared as
/// displacements from the first graded sample, since the estimate's world
/// has its origin at the soles' mid-point at the start.
nlohmann::json GradeEstimation(const std::map<std::int64_t, EstimationSample>& by_seq) {
  constexpr double kDeg = 180.0 / M_PI;
  std::int64_t n = 0, unhealthy = 0;
  double v_sq = 0, v_max = 0, tilt_sq = 0, tilt_max = 0, yaw_max = 0, yaw_final = 0;
  double t0 = 0, t_end = 0, drift_max = 0, drift_final = 0;
  Eigen::Vector3d offset0 = Eigen::Vector3d::Zero();
  std::array<bool, 2> prev_loaded{false, false}, prev_contact{false, false};
  std::array<double, 2> truth_onset{-1, -1};
  std::vector<double> delays;
  std::int64_t truth_onsets = 0, false_contacts = 0, false_contact_samples = 0;
  bool first = true;
  for (const auto& [seq, e] : by_seq) {
    if (!e.have_estimate || !e.have_state || !e.have_truth) continue;
    if (!e.healthy) ++unhealthy;
    // Contacts: every sample, from the first, healthy or not.
    for (int f = 0; f < 2; ++f) {
      if (e.loaded[f] && !prev_loaded[f]) {
        ++truth_onsets;
        truth_onset[f] = e.t;
      }
      if (e.contact[f] && !e.loaded[f]) ++false_contact_samples;
      if (e.contact[f] && !prev_contact[f]) {
        if (!e.loaded[f]) {
          ++false_contacts;
        } else if (truth_onset[f] >= 0 && e.t - truth_onset[f] <= kContactMatchWindow_s) {
          delays.push_back(e.t - truth_onset[f]);
          truth_onset[f] = -1;  // each truth onset once
        }
      }
      prev_loaded[f] = e.loaded[f];
      prev_contact[f] = e.contact[f];
    }
    // The base: from the first healthy estimate on.
    if (!e.healthy && first) continue;
    const Eigen::Vector3d offset = e.p_est - e.p_true;
    if (first) {
      first = false;
      t0 = e.t;
      offset0 = offset;
    }
    ++n;
    t_end = e.t;
    const double ev = (e.v_est - e.v_true).norm();
    v_sq += ev * ev;
    v_max = std::max(v_max, ev);
    // The rotation error in world axes: R_true R_est^T = Exp(phi).
    const Eigen::AngleAxisd err(e.q_true.normalized() * e.q_est.normalized().conjugate());
    const Eigen::Vector3d phi = err.angle() * err.axis();
    const double tilt = std::hypot(phi.x(), phi.y()) * kDeg;
    const double yaw = std::abs(phi.z()) * kDeg;
    tilt_sq += tilt * tilt;
    tilt_max = std::max(tilt_max, tilt);
    yaw_max = std::max(yaw_max, yaw);
    yaw_final = yaw;
    drift_final = (offset - offset0).norm();
    drift_max = std::max(drift_max, drift_final);
  }
  double delay_mean = 0, delay_max = 0;
  for (double d : delays) {
    delay_mean += d / static_cast<double>(delays.size());
    delay_max = std::max(delay_max, d);
  }
  const double minutes = (t_end - t0) / 60.0;
  return {
      {"samples", n},
      {"unhealthy_samples", unhealthy},
      {"base_velocity_rmse_m_s", n > 0 ? std::sqrt(v_sq / static_cast<double>(n)) : 0.0},
      {"base_velocity_max_error_m_s", v_max},
      {"roll_pitch_error_rms_deg", n > 0 ? std::sqrt(tilt_sq / static_cast<double>(n)) : 0.0},
      {"roll_pitch_error_max_deg", tilt_max},
      {"yaw_error_max_deg", yaw_max},
      {"yaw_error_final_deg", yaw_final},
      {"position_drift_max_m", drift_max},
      {"position_drift_m_per_min", minutes > 0 ? drift_final / minutes : 0.0},
      {"contact_onsets", truth_onsets},
      {"contact_onsets_detected", static_cast<std::int64_t>(delays.size())},
      {"contact_delay_mean_ms", delay_mean * 1e3},
      {"contact_delay_max_ms", delay_max * 1e3},
      {"false_contacts", false_contacts},
      {"false_contact_samples", false_contact_samples},
  };
}

}  // namespace

nlohmann::json SummarizeLog(const RobotModel& model, const std::string& log_path,
                            const RunFacts& facts) {
  lcm::LogFile log(log_path, "r");
  if (!log.good()) throw std::runtime_error(log_path + ": cannot read the LCM log");

  DynamicsWorkspace dyn(model);
  std::map<std::string, std::int64_t> per_channel;
  std::int64_t decode_errors = 0, commands = 0, states = 0, state_gaps = 0, other_runs = 0;
  std::int64_t last_state_seq = -1, last_command_seq = -1;
  // Lockstep copies: a state the simulator published again for want of an
  // answer, and the controller's answer to it again (docs/running.md).
  std::int64_t state_copies = 0, command_copies = 0;
  // The controller's longest silence while the simulator ran: the largest
  // gap between consecutive commands up to the last state's log time (after
  // it the controller only waits to be stopped). The log's time stamps do not
  // decrease (the logger writes in arrival order), so a gap is known to count
  // once a state at or after its end is logged.
  std::int64_t last_state_us = -1, last_command_us = -1;
  std::int64_t max_command_gap_us = 0;  // gaps that end at or before the last state so far
  std::int64_t pending_gap_us = 0;      // gaps that end after it
  bool have_q = false;
  ConfigVector q = ConfigVector::Zero();
  std::int64_t q_seq = -1;

  double first_trunk = std::numeric_limits<double>::quiet_NaN(), min_trunk_ratio = 1e9;
  double sim_time = 0, other_contact_time = -1;
  double min_cop_margin = std::numeric_limits<double>::infinity();
  double max_slip = 0;
  std::vector<double> tick_us;
  std::int64_t deadline_misses = 0, solver_fallbacks = 0, states_rejected = 0;
  // The CoM error: the simulator's CoM (MBC_SIM_TRUTH) against the point the
  // controller wanted it at (its status's com_desired), for the same state.
  std::vector<std::pair<double, double>> com_error;  // (t, horizontal error)
  // The pairs behind it, (seq, t, truth x, y, desired x, y): with an estimate
  // the desired point is in the estimate's world, which is mapped into the
  // simulator's after the log is read (AlignedComError).
  std::vector<ComPair> com_pairs;
  bool have_initial_com = false;
  std::array<double, 3> initial_com{0, 0, 0};
  // Paired by seq whatever order the logger heard them in: a status may come
  // after the next state's truth when the controller was preempted between
  // its command and its status.
  constexpr std::int64_t kPairing = 64;
  struct Desired {
    std::int64_t seq = -1;
    double t = 0, x = 0, y = 0;
  };
  struct TruthCom {
    std::int64_t seq = -1;
    std::array<double, 3> p_WCom{0, 0, 0};
    bool graded = false;
  };
  std::array<Desired, kPairing> desired_by_seq{};  // statuses waiting for their truth
  std::array<TruthCom, kPairing> truth_by_seq{};
  std::map<std::int64_t, EstimationSample> estimation;  // by seq, when there is an estimate
  bool have_estimate = false;
  auto slot = [&](std::int64_t seq) { return static_cast<std::size_t>(seq % kPairing); };
  auto grade = [&](TruthCom* truth, const Desired& want) {
    if (truth->graded) return;  // each state once
    truth->graded = true;
    if (!have_initial_com) {
      initial_com = truth->p_WCom;
      have_initial_com = true;
    }
    com_pairs.push_back({want.seq, want.t, truth->p_WCom[0], truth->p_WCom[1], want.x, want.y});
  };

  for (const lcm::LogEvent* ev = log.readNextEvent(); ev != nullptr; ev = log.readNextEvent()) {
    ++per_channel[ev->channel];
    if (ev->channel == bus::kStateChannel) {
      lcmt_robot_state s;
      if (!bus::DecodeExact(ev->data, static_cast<size_t>(ev->datalen), &s)) {
        ++decode_errors;
        continue;
      }
      if (facts.run_id != 0 && s.run_id != facts.run_id) {
        ++other_runs;
        continue;
      }
      if (s.seq == last_state_seq) {
        ++state_copies;
        continue;
      }
      ++states;
      last_state_us = ev->timestamp;
      max_command_gap_us = std::max(max_command_gap_us, pending_gap_us);
      pending_gap_us = 0;
      if (last_state_seq >= 0 && s.seq != last_state_seq + 1)
        state_gaps += std::abs(s.seq - last_state_seq - 1);
      last_state_seq = s.seq;
      {
        EstimationSample& e = estimation[s.seq];
        e.have_state = true;
        e.p_true = Eigen::Vector3d(s.q[0], s.q[1], s.q[2]);
        e.q_true = Eigen::Quaterniond(s.q[3], s.q[4], s.q[5], s.q[6]);
        e.v_true = Eigen::Vector3d(s.v[0], s.v[1], s.v[2]);
      }
      for (int i = 0; i < kNq; ++i) q(i) = s.q[i];
      have_q = q.allFinite();
      q_seq = s.seq;
    } else if (ev->channel == bus::kCommandChannel) {
      lcmt_joint_command c;
      if (!bus::DecodeExact(ev->data, static_cast<size_t>(ev->datalen), &c)) {
        ++decode_errors;
        continue;
      }
      if (facts.run_id != 0 && c.run_id != facts.run_id) {
        ++other_runs;
        continue;
      }
      if (c.seq == last_command_seq) {
        ++command_copies;
        continue;
      }
      last_command_seq = c.seq;
      ++commands;
      if (last_command_us >= 0) {
        const std::int64_t gap = ev->timestamp - last_command_us;
        std::int64_t* into = ev->timestamp <= last_state_us ? &max_command_gap_us : &pending_gap_us;
        *into = std::max(*into, gap);
      }
      last_command_us = ev->timestamp;
    } else if (ev->channel == bus::kControllerStatusChannel) {
      lcmt_controller_status st;
      if (!bus::DecodeExact(ev->data, static_cast<size_t>(ev->datalen), &st)) {
        ++decode_errors;
        continue;
      }
      if (facts.run_id != 0 && st.run_id != facts.run_id) {
        ++other_runs;
        continue;
      }
      if (st.tick_compute_us > 0) tick_us.push_back(st.tick_compute_us);
      deadline_misses = std::max<std::int64_t>(deadline_misses, st.deadline_misses);
      solver_fallbacks = std::max<std::int64_t>(solver_fallbacks, st.solver_fallbacks);
      states_rejected = std::max<std::int64_t>(states_rejected, st.states_rejected);
      // No desired CoM without support (the first state, before contact), nor
      // in zero-torque mode (the controller computes nothing, wants nothing).
      if (st.support == lcmt_controller_status::SUPPORT_NONE) continue;
      if (st.mode == lcmt_joint_command::MODE_ZERO) continue;
      if (st.seq < 0) continue;
      const Desired want{st.seq, static_cast<double>(st.utime) * 1e-6, st.com_desired[0],
                         st.com_desired[1]};
      TruthCom& truth = truth_by_seq[slot(st.seq)];
      if (truth.seq == st.seq) {
        grade(&truth, want);
      } else {
        desired_by_seq[slot(st.seq)] = want;
      }
    } else if (ev->channel == bus::kEstimateChannel) {
      lcmt_estimate m;
      if (!bus::DecodeExact(ev->data, static_cast<size_t>(ev->datalen), &m)) {
        ++decode_errors;
        continue;
      }
      if (facts.run_id != 0 && m.run_id != facts.run_id) {
        ++other_runs;
        continue;
      }
      have_estimate = true;
      EstimationSample& e = estimation[m.seq];
      e.have_estimate = true;
      e.t = static_cast<double>(m.utime) * 1e-6;
      e.p_est = Eigen::Vector3d(m.base_q[0], m.base_q[1], m.base_q[2]);
      e.q_est = Eigen::Quaterniond(m.base_q[3], m.base_q[4], m.base_q[5], m.base_q[6]);
      e.v_est = Eigen::Vector3d(m.base_v[0], m.base_v[1], m.base_v[2]);
      e.contact = {m.contact[0] != 0, m.contact[1] != 0};
      e.healthy = m.healthy != 0;
    } else if (ev->channel == bus::kSimTruthChannel) {
      lcmt_sim_truth t;
      if (!bus::DecodeExact(ev->data, static_cast<size_t>(ev->datalen), &t)) {
        ++decode_errors;
        continue;
      }
      if (facts.run_id != 0 && t.run_id != facts.run_id) {
        ++other_runs;
        continue;
      }
      sim_time = std::max(sim_time, static_cast<double>(t.utime) * 1e-6);
      {
        EstimationSample& e = estimation[t.seq];
        e.have_truth = true;
        e.loaded = {t.foot_loaded[0] != 0, t.foot_loaded[1] != 0};
      }
      if (t.seq >= 0) {
        TruthCom& truth = truth_by_seq[slot(t.seq)];
        truth = {t.seq, {t.com[0], t.com[1], t.com[2]}, false};
        Desired& want = desired_by_seq[slot(t.seq)];
        if (want.seq == t.seq) {
          grade(&truth, want);
          want.seq = -1;
        }
      }
      if (std::isnan(first_trunk)) first_trunk = t.trunk_height;
      if (first_trunk > 0)
        min_trunk_ratio = std::min(min_trunk_ratio, t.trunk_height / first_trunk);
      if (t.other_contact && other_contact_time < 0)
        other_contact_time = static_cast<double>(t.utime) * 1e-6;
      // CoP margin of each loaded sole, in its own frame, from the state of the same step.
      if (have_q && q_seq == t.seq) {
        UpdateKinematics(model, q, VelocityVector::Zero(), &dyn);
        for (Foot f : kFeet) {
          const int i = index(f);
          if (!t.foot_loaded[i]) continue;
          max_slip = std::max(max_slip, std::abs(t.foot_slip[i]));
          const Eigen::Vector3d p_W(t.foot_cop[i][0], t.foot_cop[i][1], t.foot_cop[i][2]);
          const Eigen::Vector3d p_S = dyn.feet[i].X_WS.inverse() * p_W;
          const ModelFoot& mf = model.foot(f);
          const double margin = std::min(mf.sole_length / 2 - std::abs(p_S.x()),
                                         mf.sole_width / 2 - std::abs(p_S.y()));
          min_cop_margin = std::min(min_cop_margin, margin);
        }
      }
    }
  }

  // Survival, DESIGN.md: no link but the soles touched anything, the trunk
  // stayed above 70 % of its initial height, and the scenario ran to its end.
  const bool ran_to_end = sim_time >= facts.duration_s - 1.5 * facts.control_period_s;
  std::string fall_reason;
  if (!facts.process_failure.empty()) {
    fall_reason = facts.process_failure;
  } else if (other_contact_time >= 0) {
    char buf[96];
    std::snprintf(buf, sizeof(buf), "a link other than the soles touched at t = %.3f s",
                  other_contact_time);
    fall_reason = buf;
  } else if (min_trunk_ratio < 0.7) {
    fall_reason = "the trunk sank below 70 % of its initial height";
  } else if (!ran_to_end) {
    char buf[96];
    std::snprintf(buf, sizeof(buf), "the run ended at t = %.3f s of %.3f s", sim_time,
                  facts.duration_s);
    fall_reason = buf;
  }

  com_error = AlignedComError(com_pairs, estimation, have_estimate);
  double max_err = 0, final_err = 0;
  for (const auto& [t, e] : com_error) max_err = std::max(max_err, e);
  if (!com_error.empty()) final_err = com_error.back().second;
  nlohmann::json pushes = nlohmann::json::array();
  for (const auto& [start, end] : facts.pushes) {
    // The last time after the push start at which the error was >= 1 cm.
    double last_above = -1;
    double peak = 0;
    for (const auto& [t, e] : com_error) {
      if (t < start) continue;
      peak = std::max(peak, e);
      if (e >= kSettleThreshold_m) last_above = t;
    }
    nlohmann::json p = {{"start_s", start}, {"end_s", end}, {"peak_com_error_m", peak}};
    p["settle_time_s"] = last_above < 0 ? 0.0 : last_above - start;
    p["settled"] =
        last_above < 0 || (!com_error.empty() && com_error.back().second < kSettleThreshold_m);
    pushes.push_back(p);
  }

  nlohmann::json channels = nlohmann::json::object();
  for (const auto& [name, n] : per_channel) channels[name] = n;
  nlohmann::json out = {
      {"scenario", facts.scenario},
      {"robot", model.name()},
      {"robot_file", model.robot_file()},
      {"survived", fall_reason.empty()},
      {"fall_reason", fall_reason.empty() ? nlohmann::json(nullptr) : nlohmann::json(fall_reason)},
      {"sim_time_s", sim_time},
      {"wall_time_s", facts.wall_time_s},
      {"real_time_factor", facts.wall_time_s > 0 ? sim_time / facts.wall_time_s : 0.0},
      // Ticks as the controller counted them (the log may have missed some).
      // With restarts, the last controller counted only its own.
      {"ticks", facts.controller_restarts.empty()
                    ? facts.controller_summary.value("commands_sent", commands)
                    : commands},
      {"max_com_error_m", max_err},
      {"initial_com_m", initial_com},
      {"final_com_error_m", final_err},
      {"min_cop_margin_m", std::isfinite(min_cop_margin) ? min_cop_margin : 0.0},
      {"max_foot_slip_m", max_slip},
      // The controller's own histogram when it reported one (it sees every
      // tick; the log may miss a few), else the status messages in the log.
      {"tick_us",
       facts.controller_summary.contains("tick_us")
           ? facts.controller_summary["tick_us"]
           : nlohmann::json{{"p50", Quantile(tick_us, 0.5)},
                            {"p99", Quantile(tick_us, 0.99)},
                            {"max", tick_us.empty()
                                        ? 0.0
                                        : *std::max_element(tick_us.begin(), tick_us.end())}}},
      {"deadline_misses", facts.controller_summary.value("deadline_misses", deadline_misses)},
      {"command_stream_hash", facts.controller_summary.value("command_stream_hash", std::string())},
      {"commands_late", facts.sim_summary.value("commands_late", 0)},
      // Lockstep over UDP: states the simulator published again for want of
      // an answer, and those the controller answered again as it had.
      {"states_resent", facts.sim_summary.value("states_resent", 0)},
      {"states_repeated", facts.controller_summary.value("states_repeated", 0)},
      // State published to the command answering it arriving at the
      // simulator (its receive thread's wall clock), over the commands applied.
      {"command_latency_us",
       facts.sim_summary.value(
           "command_latency_us",
           nlohmann::json{{"p50", 0.0}, {"p99", 0.0}, {"max", 0.0}, {"count", 0}})},
      {"realtime_overruns", facts.sim_summary.value("realtime_overruns", 0)},
      {"commands_on_time", facts.sim_summary.value("commands_on_time", 0)},
      {"commands_rejected", facts.sim_summary.value("commands_rejected", 0)},
      {"commands_rejected_by",
       facts.sim_summary.value("commands_rejected_by", nlohmann::json::object())},
      {"hold_expired_steps", facts.sim_summary.value("hold_expired_steps", 0)},
      {"solver_fallbacks", solver_fallbacks},
      {"states_rejected", states_rejected},
      {"states_rejected_by",
       facts.controller_summary.value("states_rejected_by", nlohmann::json::object())},
      {"safe_mode_entries", facts.controller_summary.value("safe_mode_entries", 0)},
      {"max_command_gap_s", static_cast<double>(max_command_gap_us) * 1e-6},
      {"min_trunk_height_ratio", min_trunk_ratio > 1e8 ? 1.0 : min_trunk_ratio},
      {"pushes", pushes},
      {"log",
       {{"messages", channels},
        {"commands", commands},
        {"states", states},
        {"state_seq_gaps", state_gaps},
        {"state_copies", state_copies},
        {"command_copies", command_copies},
        {"undecodable", decode_errors},
        {"other_runs", other_runs}}},
  };
  if (!facts.faults_summary.empty()) out["faults"] = facts.faults_summary;
  if (have_estimate) {
    out["estimation"] = GradeEstimation(estimation);
    if (facts.controller_summary.contains("estimator")) {
      const nlohmann::json& e = facts.controller_summary["estimator"];
      out["estimation"]["estimate_unusable"] = e.value("estimate_unusable", 0);
      if (e.contains("sensor_faults")) out["estimation"]["sensor_faults"] = e["sensor_faults"];
      if (e.contains("faults_seen_names")) {
        out["estimation"]["faults_seen"] = e["faults_seen_names"];
      }
    }
  }
  if (!facts.controller_restarts.empty()) {
    nlohmann::json r = nlohmann::json::array();
    for (const auto& [why, t] : facts.controller_restarts) {
      r.push_back({{"reason", why}, {"sim_time_s", t}});
    }
    out["controller_restarts"] = r;
  }
  return out;
}

}  // namespace mbc::run
