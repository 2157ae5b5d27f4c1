#include "mbc/msgs/message_types.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <type_traits>

#include "mbc/bus/inbox.h"
#include "mbc/lcmt_controller_status.hpp"
#include "mbc/lcmt_estimate.hpp"
#include "mbc/lcmt_joint_command.hpp"
#include "mbc/lcmt_push_request.hpp"
#include "mbc/lcmt_robot_state.hpp"
#include "mbc/lcmt_sensors.hpp"
#include "mbc/lcmt_sim_truth.hpp"
#include "mbc/lcmt_text_status.hpp"

namespace mbc::msgs {
namespace {

/// Appends scalars and arrays of any dimension as flattened fields.
struct Flattener {
  std::vector<Field>* out;

  template <class T>
  void Scalar(const std::string& name, const T& value) {
    Field f;
    f.name = name;
    if constexpr (std::is_same_v<T, std::string>) {
      f.kind = Field::Kind::kText;
      f.text = value;
    } else if constexpr (std::is_floating_point_v<T>) {
      f.kind = Field::Kind::kReal;
      f.real = static_cast<double>(value);
    } else {
      f.kind = Field::Kind::kInteger;
      // int8_t fields (mode, support, flags) are numbers: the sign is meant.
      f.integer = static_cast<std::int64_t>(value);  // NOLINT(bugprone-signed-char-misuse)
    }
    out->push_back(std::move(f));
  }
  template <class T>
  void operator()(const std::string& name, const T& value) {
    if constexpr (std::is_array_v<T>) {
      for (std::size_t i = 0; i < std::extent_v<T>; ++i)
        (*this)(name + "_" + std::to_string(i), value[i]);
    } else {
      Scalar(name, value);
    }
  }
};

// The field lists follow lcmtypes/*.lcm in order; names come from the
// identifiers themselves, and message_types_test checks the lists against
// the .lcm files.
#define MBC_F(x) v(#x, m.x)
template <class V>
void Visit(const lcmt_robot_state& m, V& v) {
  MBC_F(utime);
  MBC_F(run_id);
  MBC_F(seq);
  MBC_F(q);
  MBC_F(v);
  MBC_F(foot_contact);
  MBC_F(crc32);
}
template <class V>
void Visit(const lcmt_joint_command& m, V& v) {
  MBC_F(utime);
  MBC_F(run_id);
  MBC_F(seq);
  MBC_F(tau);
  MBC_F(mode);
  MBC_F(crc32);
}
template <class V>
void Visit(const lcmt_push_request& m, V& v) {
  MBC_F(utime);
  MBC_F(run_id);
  MBC_F(push_id);
  MBC_F(body);
  MBC_F(point);
  MBC_F(force);
  MBC_F(start_time);
  MBC_F(duration);
}
template <class V>
void Visit(const lcmt_controller_status& m, V& v) {
  MBC_F(utime);
  MBC_F(run_id);
  MBC_F(seq);
  MBC_F(tick);
  MBC_F(mode);
  MBC_F(support);
  MBC_F(solver_status);
  MBC_F(fault_flags);
  MBC_F(com);
  MBC_F(com_velocity);
  MBC_F(com_desired);
  MBC_F(ldot_desired);
  MBC_F(kdot_desired);
  MBC_F(ldot_admissible);
  MBC_F(kdot_admissible);
  MBC_F(foot_force);
  MBC_F(foot_cop);
  MBC_F(foot_normal_moment);
  MBC_F(tick_compute_us);
  MBC_F(deadline_misses);
  MBC_F(states_rejected);
  MBC_F(solver_fallbacks);
  MBC_F(states_rejected_by);
}
template <class V>
void Visit(const lcmt_sim_truth& m, V& v) {
  MBC_F(utime);
  MBC_F(run_id);
  MBC_F(seq);
  MBC_F(foot_wrench);
  MBC_F(foot_cop);
  MBC_F(foot_loaded);
  MBC_F(foot_slip);
  MBC_F(plate_position);
  MBC_F(plate_quaternion);
  MBC_F(plate_velocity);
  MBC_F(com);
  MBC_F(com_velocity);
  MBC_F(trunk_height);
  MBC_F(push_force);
  MBC_F(push_point);
  MBC_F(other_contact);
  MBC_F(other_contact_link);
  MBC_F(energy);
}
template <class V>
void Visit(const lcmt_sensors& m, V& v) {
  MBC_F(utime);
  MBC_F(run_id);
  MBC_F(seq);
  MBC_F(gyro);
  MBC_F(accelerometer);
  MBC_F(joint_position);
  MBC_F(joint_velocity);
  MBC_F(ankle_wrench);
  MBC_F(crc32);
}
template <class V>
void Visit(const lcmt_estimate& m, V& v) {
  MBC_F(utime);
  MBC_F(run_id);
  MBC_F(seq);
  MBC_F(base_q);
  MBC_F(base_v);
  MBC_F(contact);
  MBC_F(healthy);
  MBC_F(faults);
  MBC_F(nis);
  MBC_F(variance);
  MBC_F(rejected_inputs);
  MBC_F(gated_updates);
}
template <class V>
void Visit(const lcmt_text_status& m, V& v) {
  MBC_F(utime);
  MBC_F(run_id);
  MBC_F(source);
  MBC_F(level);
  MBC_F(code);
  MBC_F(text);
}
#undef MBC_F

template <class Msg>
bool FlattenAs(const void* data, std::size_t size, std::vector<Field>* fields) {
  fields->clear();
  Msg m{};
  if (!bus::DecodeExact(data, size, &m)) return false;
  Flattener flat{fields};
  Visit(m, flat);
  return true;
}

template <class Msg>
bool DecodesAs(const void* data, std::size_t size) {
  Msg m{};
  return bus::DecodeExact(data, size, &m);
}

template <class Msg>
bool SequenceOf(const void* data, std::size_t size, std::int64_t* run_id, std::int64_t* seq) {
  Msg m{};
  if (!bus::DecodeExact(data, size, &m)) return false;
  *run_id = m.run_id;
  *seq = m.seq;
  return true;
}

bool NoSequence(const void*, std::size_t, std::int64_t*, std::int64_t*) { return false; }

template <class Msg, bool kHasSeq>
MessageType Entry() {
  if constexpr (kHasSeq) {
    return {std::string("mbc.") + Msg::getTypeName(), Msg::getHash(), &FlattenAs<Msg>,
            &DecodesAs<Msg>, &SequenceOf<Msg>};
  } else {
    return {std::string("mbc.") + Msg::getTypeName(), Msg::getHash(), &FlattenAs<Msg>,
            &DecodesAs<Msg>, &NoSequence};
  }
}

}  // namespace

double Field::AsDouble() const {
  switch (kind) {
    case Kind::kInteger:
      return static_cast<double>(integer);
    case Kind::kReal:
      return real;
    case Kind::kText:
      break;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

const std::vector<MessageType>& KnownTypes() {
  static const std::vector<MessageType> types = {
      Entry<lcmt_robot_state, true>(),       Entry<lcmt_joint_command, true>(),
      Entry<lcmt_controller_status, true>(), Entry<lcmt_sim_truth, true>(),
      Entry<lcmt_sensors, true>(),           Entry<lcmt_push_request, false>(),
      Entry<lcmt_estimate, true>(),          Entry<lcmt_text_status, false>()};
  return types;
}

std::optional<std::int64_t> Fingerprint(const void* data, std::size_t size) {
  if (size < 8) return std::nullopt;
  const auto* b = static_cast<const unsigned char*>(data);
  std::uint64_t h = 0;
  for (int i = 0; i < 8; ++i) h = (h << 8) | b[i];
  return static_cast<std::int64_t>(h);
}

const MessageType* FindType(const void* data, std::size_t size) {
  const std::optional<std::int64_t> fp = Fingerprint(data, size);
  if (!fp) return nullptr;
  for (const MessageType& t : KnownTypes()) {
    if (t.fingerprint == *fp) return &t;
  }
  return nullptr;
}

std::string FormatValue(const Field& f) {
  char buf[40];
  switch (f.kind) {
    case Field::Kind::kInteger:
      std::snprintf(buf, sizeof(buf), "%lld", static_cast<long long>(f.integer));
      return buf;
    case Field::Kind::kReal:
      std::snprintf(buf, sizeof(buf), "%.17g", f.real);
      return buf;
    case Field::Kind::kText:
      break;
  }
  return f.text;
}

}  // namespace mbc::msgs
